#include "app/Args.h"

#include <charconv>

#include "net/Utf8.h"

namespace lantern::app {

Args::Args(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) m_args.emplace_back(argv[i]);
    m_used.assign(m_args.size(), false);
}

bool Args::flag(const std::string& name) {
    bool found = false;
    for (size_t i = 0; i < m_args.size(); ++i) {
        if (!m_used[i] && m_args[i] == name) m_used[i] = found = true;
    }
    return found;
}

bool Args::has(const std::string& name) const {
    for (size_t i = 0; i < m_args.size(); ++i)
        if (!m_used[i] && (m_args[i] == name || m_args[i].rfind(name + "=", 0) == 0)) return true;
    return false;
}

std::optional<std::string> Args::value(const std::string& name) {
    auto all = values(name);
    if (all.empty()) return std::nullopt;
    return all.back();
}

std::vector<std::string> Args::values(const std::string& name) {
    std::vector<std::string> out;
    for (size_t i = 0; i < m_args.size(); ++i) {
        if (m_used[i]) continue;
        if (m_args[i] == name) {
            m_used[i] = true;
            if (i + 1 < m_args.size()) {
                m_used[i + 1] = true;
                out.push_back(m_args[++i]);
            } else {
                m_error = name + " needs a value";
            }
        } else if (m_args[i].rfind(name + "=", 0) == 0) {
            m_used[i] = true;
            out.push_back(m_args[i].substr(name.size() + 1));
        }
    }
    return out;
}

Result<uint32_t> Args::number(const std::string& name, uint32_t fallback, uint32_t lo,
                              uint32_t hi) {
    auto text = value(name);
    if (!text) return fallback;
    uint32_t v = 0;
    auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
    if (ec != std::errc() || end != text->data() + text->size()) {
        return makeError(name + " '" + *text + "': not a whole number");
    }
    if (v < lo || v > hi) {
        return makeError(name + " " + *text + ": must be between " + std::to_string(lo) + " and " +
                         std::to_string(hi));
    }
    return v;
}

Result<std::string> Args::text(const std::string& name, std::string fallback) {
    auto text = value(name);
    if (!text) return fallback;
    if (const auto bad = net::checkText(*text))
        return makeError(name + ": " + net::describe(*bad) + "; it must be printable UTF-8 text");
    return *text;
}

Result<void> Args::finish() const {
    if (!m_error.empty()) return makeError(m_error);
    for (size_t i = 0; i < m_args.size(); ++i) {
        if (!m_used[i]) return makeError("unknown argument '" + m_args[i] + "'");
    }
    return {};
}

Result<Size> parseSize(const std::string& text, const std::string& flag) {
    const auto x = text.find('x');
    Size s;
    if (x != std::string::npos) {
        auto a = std::from_chars(text.data(), text.data() + x, s.width);
        auto b = std::from_chars(text.data() + x + 1, text.data() + text.size(), s.height);
        if (a.ec == std::errc() && b.ec == std::errc() && a.ptr == text.data() + x &&
            b.ptr == text.data() + text.size() && s.width >= 16 && s.height >= 16 &&
            s.width <= 8192 && s.height <= 8192) {
            return s;
        }
    }
    return makeError(flag + " '" + text + "': expected WIDTHxHEIGHT, each 16..8192 (e.g. 640x360)");
}

}  // namespace lantern::app
