#include "app/Args.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <deque>
#include <functional>
#include <sstream>

#include "net/Utf8.h"

namespace lantern::app {

namespace {

// "usage: lantern host [--port P] ..." and what the command does, then CLI11's list of
// options; operands are listed by their type alone ("FILE.jsonl... ...").
class UsageFormatter : public CLI::Formatter {
public:
    explicit UsageFormatter(std::string synopsis) : m_synopsis(std::move(synopsis)) {}
    std::string make_description(const CLI::App*) const override { return ""; }
    std::string make_usage(const CLI::App* app, std::string) const override {
        const std::string about = app->get_description();
        return "usage: lantern " + m_synopsis + "\n" + (about.empty() ? "" : about + "\n");
    }
    std::string make_option_name(const CLI::Option* opt, bool positional) const override {
        return positional ? "" : CLI::Formatter::make_option_name(opt, positional);
    }

private:
    std::string m_synopsis;
};

// The option a CLI11 error message is about: "--port: 1 required TEXT missing" → "--port".
std::string optionOf(const std::string& message) {
    const size_t colon = message.find(':');
    return colon == std::string::npos ? message : message.substr(0, colon);
}

}  // namespace

struct Args::Impl {
    CLI::App app;
    // Checks run after CLI11 has read argv, in declaration order: the first error wins.
    std::vector<std::function<Result<void>()>> checks;
    std::deque<std::string> raw;  // numbers and texts as given (stable addresses)

    Impl(const std::string& command, const std::string& about) : app(about, "lantern " + command) {}

    CLI::Option* add(const std::string& name, std::string& into, const std::string& type,
                     const std::string& help) {
        CLI::Option* o = app.add_option(name, into, help)->type_name(type);
        o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
        if (help.empty()) o->group("");
        return o;
    }
};

Args::Args(const std::string& command, const std::string& synopsis, const std::string& about)
    : m(std::make_unique<Impl>(command, about)) {
    m->app.formatter(std::make_shared<UsageFormatter>(synopsis));
    m->app.set_help_flag("-h,--help", "this text");
    m->app.allow_extras();  // unknown arguments are reported in our words (parse)
}

Args::~Args() = default;

void Args::flag(const std::string& name, bool& out, const std::string& help) {
    CLI::Option* o = m->app.add_flag(name, out, help);
    if (help.empty()) o->group("");
}

void Args::value(const std::string& name, std::string& out, const std::string& type,
                 const std::string& help) {
    m->add(name, out, type, out.empty() || help.empty() ? help : help + " (default " + out + ")");
}

void Args::value(const std::string& name, std::optional<std::string>& out, const std::string& type,
                 const std::string& help) {
    std::string& raw = m->raw.emplace_back();
    CLI::Option* o = m->add(name, raw, type, help);
    m->checks.push_back([o, &raw, &out]() -> Result<void> {
        if (o->count() > 0) out = raw;
        return {};
    });
}

void Args::values(const std::string& name, std::vector<std::string>& out, const std::string& type,
                  const std::string& help) {
    CLI::Option* o = m->app.add_option(name, out, help)->type_name(type);
    o->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
    if (help.empty()) o->group("");
}

void Args::number(const std::string& name, uint32_t& out, uint32_t lo, uint32_t hi,
                  const std::string& help) {
    std::string& raw = m->raw.emplace_back();
    const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
    CLI::Option* o = m->add(name, raw, range,
                            help.empty() ? help : help + " (default " + std::to_string(out) + ")");
    m->checks.push_back([=, &raw, &out]() -> Result<void> {
        if (o->count() == 0) return {};
        uint32_t v = 0;
        auto [end, ec] = std::from_chars(raw.data(), raw.data() + raw.size(), v);
        if (ec != std::errc() || end != raw.data() + raw.size() || raw.empty())
            return makeError(name + " '" + raw + "': not a whole number");
        if (v < lo || v > hi)
            return makeError(name + " " + raw + ": must be between " + std::to_string(lo) +
                             " and " + std::to_string(hi));
        out = v;
        return {};
    });
}

void Args::text(const std::string& name, std::string& out, const std::string& help) {
    std::string& raw = m->raw.emplace_back();
    CLI::Option* o =
        m->add(name, raw, "TEXT", out.empty() ? help : help + " (default " + out + ")");
    m->checks.push_back([=, &raw, &out]() -> Result<void> {
        if (o->count() == 0) return {};
        if (const auto bad = net::checkText(raw))
            return makeError(name + ": " + net::describe(*bad) +
                             "; it must be printable UTF-8 text");
        out = raw;
        return {};
    });
}

void Args::operands(std::vector<std::string>& out, const std::string& type,
                    const std::string& help) {
    m->app.add_option("operands", out, help)->type_name(type);
}

void Args::footer(const std::string& text) {
    m->app.footer(text);
}

std::string Args::usage() const {
    return m->app.help();
}

Result<bool> Args::parse(int argc, char** argv, int first) {
    std::vector<std::string> args;
    for (int i = argc - 1; i >= first; --i) args.emplace_back(argv[i]);  // CLI11: reversed
    try {
        m->app.parse(args);
    } catch (const CLI::CallForHelp&) {
        std::fputs(usage().c_str(), stdout);
        return true;
    } catch (const CLI::ArgumentMismatch& e) {
        return makeError(optionOf(e.what()) + " needs a value");
    } catch (const CLI::ParseError& e) {
        return makeError(e.what());
    }
    if (const auto extra = m->app.remaining(); !extra.empty())
        return makeError("unknown argument '" + extra.front() + "'");
    for (const auto& check : m->checks)
        if (auto ok = check(); !ok) return makeError(ok.error());
    return false;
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
