// Result<T>: the return type of recoverable failures (assets, packets, config).
// Contract: value type; holds either a T or a human-readable message that names
// the file/field/peer and the reason. No exceptions cross module boundaries.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace lantern {

struct Error {
    std::string message;
};

template <typename T>
class [[nodiscard]] Result {
public:
    Result(T value) : m_state(std::move(value)) {}
    Result(Error error) : m_state(std::move(error)) {}

    bool ok() const { return std::holds_alternative<T>(m_state); }
    explicit operator bool() const { return ok(); }

    T& value() {
        assert(ok());
        return std::get<T>(m_state);
    }
    const T& value() const {
        assert(ok());
        return std::get<T>(m_state);
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() { return value(); }

    const std::string& error() const {
        assert(!ok());
        return std::get<Error>(m_state).message;
    }

private:
    std::variant<T, Error> m_state;
};

template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : m_error(std::move(error.message)) {}

    bool ok() const { return !m_error.has_value(); }
    explicit operator bool() const { return ok(); }
    const std::string& error() const {
        assert(!ok());
        return *m_error;
    }

private:
    std::optional<std::string> m_error;
};

inline Error makeError(std::string message) {
    return Error{std::move(message)};
}

}  // namespace lantern
