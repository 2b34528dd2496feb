#include "script.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/exceptions.h"

namespace sculpt {
namespace {

double number(const std::string& s, const std::string& what) {
    double v = 0;
    const char* end = s.data() + s.size();
    const auto [p, ec] = std::from_chars(s.data(), end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v))
        throw isoray::UsageError(what + " must be a finite number, not '" + s + "'");
    return v;
}

Eigen::Vector3d triple(const std::vector<std::string>& w, std::size_t at, const std::string& what) {
    if (at + 3 > w.size()) throw isoray::UsageError(what + " needs three numbers x y z");
    return {number(w[at], what), number(w[at + 1], what), number(w[at + 2], what)};
}

std::vector<ScriptEdit> parse_line(const std::string& text, int line, double truncation) {
    std::vector<std::string> w;
    std::istringstream words(text.substr(0, text.find('#')));
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) return {};
    if (w[0] == "player") {
        ScriptEdit e;
        e.player = true;
        e.at = triple(w, 1, "the player's position");
        if (w.size() > 4) throw isoray::UsageError("player takes a position x y z only");
        e.line = line;
        return {e};
    }
    Brush b;
    const std::string& mode = w[0];
    if (mode == "add") b.mode = Mode::Add;
    else if (mode == "subtract") b.mode = Mode::Subtract;
    else if (mode == "smooth") b.mode = Mode::Smooth;
    else if (mode == "set") b.mode = Mode::Set;
    else
        throw isoray::UsageError("unknown mode '" + mode +
                                 "' (add, subtract, smooth, set, or player)");
    if (w.size() < 2) throw isoray::UsageError("a shape must follow the mode (sphere, box)");
    if (w[1] == "sphere") b.shape = Shape::Sphere;
    else if (w[1] == "box") b.shape = Shape::Box;
    else throw isoray::UsageError("unknown shape '" + w[1] + "' (sphere, box)");
    const Eigen::Vector3d from = triple(w, 2, "the position");
    Eigen::Vector3d to = from;
    long steps = 1;
    std::size_t at = 5;
    if (at < w.size() && w[at] == "to") {
        to = triple(w, at + 1, "the stroke's end");
        if (at + 5 >= w.size() || w[at + 4] != "steps")
            throw isoray::UsageError("a stroke's end must be followed by 'steps N'");
        const double n = number(w[at + 5], "steps");
        if (n != std::floor(n) || n < 2 || n > 100000)
            throw isoray::UsageError("steps must be a whole number 2 to 100000");
        steps = long(n);
        at += 6;
    }
    bool sized = false;
    for (; at < w.size(); ++at) {
        const std::size_t eq = w[at].find('=');
        if (eq == std::string::npos)
            throw isoray::UsageError("expected KEY=VALUE, not '" + w[at] + "'");
        const std::string key = w[at].substr(0, eq), value = w[at].substr(eq + 1);
        if (key == "radius" && b.shape == Shape::Sphere) {
            b.radius = number(value, "radius");
            sized = true;
        } else if (key == "half" && b.shape == Shape::Box) {
            std::vector<std::string> parts;
            std::istringstream in(value);
            for (std::string s; std::getline(in, s, ',');) parts.push_back(s);
            if (parts.size() != 3) throw isoray::UsageError("half must be HX,HY,HZ");
            b.half = triple(parts, 0, "half");
            sized = true;
        } else if (key == "blend" && (b.mode == Mode::Add || b.mode == Mode::Subtract)) {
            b.blend = number(value, "blend");
        } else if (key == "strength" && b.mode == Mode::Smooth) {
            b.strength = number(value, "strength");
        } else {
            throw isoray::UsageError("'" + key + "' is not a key of " + mode + " " + w[1] +
                                     " (sphere: radius; box: half; add, subtract: blend; "
                                     "smooth: strength)");
        }
    }
    if (!sized)
        throw isoray::UsageError(b.shape == Shape::Sphere ? "a sphere needs radius=R"
                                                          : "a box needs half=HX,HY,HZ");
    std::vector<ScriptEdit> out;
    for (long s = 0; s < steps; ++s) {
        const double t = steps == 1 ? 0.0 : double(s) / double(steps - 1);
        Brush e = b;
        e.centre = from + t * (to - from);
        check(e, truncation);
        out.push_back({.brush = e, .line = line});
    }
    return out;
}

}  // namespace

std::vector<ScriptEdit> parse_script(std::istream& in, const std::string& name,
                                     double truncation) {
    std::vector<ScriptEdit> out;
    int line = 0;
    for (std::string text; std::getline(in, text);) {
        ++line;
        try {
            for (ScriptEdit& e : parse_line(text, line, truncation)) out.push_back(e);
        } catch (const isoray::UsageError& e) {
            throw isoray::UsageError(name + ":" + std::to_string(line) + ": " + e.what());
        }
    }
    if (in.bad()) throw isoray::IoError(name + ": read failed");
    return out;
}

std::vector<ScriptEdit> read_script(const std::filesystem::path& path, double truncation) {
    std::ifstream in(path);
    if (!in) throw isoray::UsageError(path.string() + ": cannot open the script");
    return parse_script(in, path.string(), truncation);
}

}  // namespace sculpt
