#include "io/json_reader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/errors.h"

namespace mmsim {

namespace {
const char* typeName(const nlohmann::json& v) {
    if (v.is_number()) return "a number";
    if (v.is_boolean()) return "a boolean";
    if (v.is_string()) return "a string";
    if (v.is_array()) return "an array";
    if (v.is_object()) return "an object";
    return "null";
}
}  // namespace

std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

void sceneError(const std::string& path, const std::string& what) {
    throw Error(ErrorKind::InvalidScene, path + ": " + what);
}

ObjectReader::ObjectReader(const nlohmann::json& object, std::string path, nlohmann::json& resolved)
    : object_(object), path_(std::move(path)), resolved_(resolved) {
    if (!object_.is_object()) sceneError(path_.empty() ? "scene" : path_, std::string("must be an object, not ") + typeName(object_));
    if (!resolved_.is_object()) resolved_ = nlohmann::json::object();
}

void ObjectReader::fail(const std::string& key, const std::string& what) const { sceneError(childPath(key), what); }

const nlohmann::json& ObjectReader::require(const std::string& key) const {
    if (!object_.contains(key)) fail(key, "is required");
    return object_.at(key);
}

double ObjectReader::checkedNumber(const std::string& key, const nlohmann::json& v, Range range) const {
    if (!v.is_number()) fail(key, std::string("must be a number, not ") + typeName(v));
    const double d = v.get<double>();
    if (!range.contains(d)) fail(key, "= " + formatNumber(d) + " is out of range: must be " + range.describe());
    return d;
}

double ObjectReader::number(const std::string& key, Range range) {
    const double d = checkedNumber(key, require(key), range);
    read_.push_back(key);
    resolved_[key] = d;
    return d;
}

double ObjectReader::number(const std::string& key, double fallback, Range range) {
    if (!has(key)) {
        read_.push_back(key);
        resolved_[key] = fallback;
        return fallback;
    }
    return number(key, range);
}

int ObjectReader::integer(const std::string& key, Range range) {
    const nlohmann::json& v = require(key);
    if (!v.is_number_integer() && !(v.is_number() && std::floor(v.get<double>()) == v.get<double>()))
        fail(key, std::string("must be an integer, not ") + (v.is_number() ? formatNumber(v.get<double>()) : typeName(v)));
    const double d = checkedNumber(key, v, range);
    if (std::fabs(d) > 2e9) fail(key, "= " + formatNumber(d) + " is too large for an integer setting");
    read_.push_back(key);
    resolved_[key] = int(d);
    return int(d);
}

int ObjectReader::integer(const std::string& key, int fallback, Range range) {
    if (!has(key)) {
        read_.push_back(key);
        resolved_[key] = fallback;
        return fallback;
    }
    return integer(key, range);
}

bool ObjectReader::boolean(const std::string& key, bool fallback) {
    read_.push_back(key);
    if (!has(key)) {
        resolved_[key] = fallback;
        return fallback;
    }
    const nlohmann::json& v = object_.at(key);
    if (!v.is_boolean()) fail(key, std::string("must be true or false, not ") + typeName(v));
    resolved_[key] = v.get<bool>();
    return v.get<bool>();
}

std::string ObjectReader::string(const std::string& key) {
    const nlohmann::json& v = require(key);
    if (!v.is_string()) fail(key, std::string("must be a string, not ") + typeName(v));
    read_.push_back(key);
    resolved_[key] = v.get<std::string>();
    return v.get<std::string>();
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) {
    if (!has(key)) {
        read_.push_back(key);
        resolved_[key] = fallback;
        return fallback;
    }
    return string(key);
}

namespace {
std::string joinQuoted(const std::vector<std::string>& items) {
    std::string s;
    for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", \"" : "\"") + items[i] + "\"";
    return s;
}
}  // namespace

std::string ObjectReader::choice(const std::string& key, const std::vector<std::string>& allowed) {
    const std::string v = string(key);
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
        fail(key, "= \"" + v + "\" is not allowed: must be one of " + joinQuoted(allowed));
    return v;
}

std::string ObjectReader::choice(const std::string& key, const std::string& fallback,
                                 const std::vector<std::string>& allowed) {
    if (!has(key)) return string(key, fallback);
    return choice(key, allowed);
}

std::array<double, 3> ObjectReader::vec3(const std::string& key, Range range) {
    const nlohmann::json& v = require(key);
    if (!v.is_array() || v.size() != 3) fail(key, "must be an array of 3 numbers, like [0, 1, 0]");
    std::array<double, 3> out{};
    for (int k = 0; k < 3; ++k) out[k] = checkedNumber(key + "[" + std::to_string(k) + "]", v[k], range);
    read_.push_back(key);
    resolved_[key] = out;
    return out;
}

std::array<double, 3> ObjectReader::vec3(const std::string& key, std::array<double, 3> fallback, Range range) {
    if (!has(key)) {
        read_.push_back(key);
        resolved_[key] = fallback;
        return fallback;
    }
    return vec3(key, range);
}

std::vector<std::string> ObjectReader::stringList(const std::string& key, const std::vector<std::string>& allowed,
                                                  const std::vector<std::string>& fallback) {
    read_.push_back(key);
    std::vector<std::string> out;
    if (!has(key)) {
        resolved_[key] = fallback;
        return fallback;
    }
    const nlohmann::json& v = object_.at(key);
    if (!v.is_array()) fail(key, "must be an array of strings");
    for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string itemPath = key + "[" + std::to_string(i) + "]";
        if (!v[i].is_string()) fail(itemPath, std::string("must be a string, not ") + typeName(v[i]));
        const std::string s = v[i].get<std::string>();
        if (std::find(allowed.begin(), allowed.end(), s) == allowed.end())
            fail(itemPath, "= \"" + s + "\" is not allowed: must be one of " + joinQuoted(allowed));
        out.push_back(s);
    }
    resolved_[key] = out;
    return out;
}

void ObjectReader::read(const ParameterSpec& spec, ParameterValues& values) {
    const double fallback = spec.computedDefault ? spec.computedDefault(values) : spec.fallback;
    switch (spec.type) {
        case ParameterType::Number:
            values.setNumber(spec.key, spec.required ? number(spec.key, spec.range) : number(spec.key, fallback, spec.range));
            break;
        case ParameterType::Integer:
            values.setNumber(spec.key, spec.required ? integer(spec.key, spec.range)
                                                     : integer(spec.key, int(fallback), spec.range));
            break;
        case ParameterType::Boolean: values.setNumber(spec.key, boolean(spec.key, fallback != 0.0) ? 1.0 : 0.0); break;
        case ParameterType::Choice:
            values.setChoice(spec.key, spec.required ? choice(spec.key, spec.choices)
                                                     : choice(spec.key,
                                                              spec.computedChoice ? spec.computedChoice(values)
                                                                                  : spec.fallbackChoice,
                                                              spec.choices));
            break;
        case ParameterType::Fractions: fractions(spec, values); break;
    }
}

void ObjectReader::fractions(const ParameterSpec& spec, ParameterValues& values) {
    if (!has(spec.key)) {
        known(spec.key);
        return;
    }
    const nlohmann::json& o = child(spec.key, nlohmann::json::value_t::object);
    if (o.empty()) fail(spec.key, "must name at least one of " + joinQuoted(spec.choices));
    double sum = 0.0;
    nlohmann::json resolved = nlohmann::json::object();
    for (auto it = o.begin(); it != o.end(); ++it) {
        const std::string entry = spec.key + "." + it.key();
        if (std::find(spec.choices.begin(), spec.choices.end(), it.key()) == spec.choices.end())
            fail(entry, "is not allowed: must be one of " + joinQuoted(spec.choices));
        const double v = checkedNumber(entry, it.value(), Range::closed(0.0, 1.0));
        values.setNumber(entry, v);
        resolved[it.key()] = v;
        sum += v;
    }
    // Decimal fractions (1/3 as 0.333) are taken as given and normalised by the module.
    if (std::fabs(sum - 1.0) > 1e-3) fail(spec.key, "sums to " + formatNumber(sum) + ": the fractions must sum to 1");
    resolved_[spec.key] = resolved;
}

const nlohmann::json& ObjectReader::child(const std::string& key, nlohmann::json::value_t type) {
    const nlohmann::json& v = require(key);
    if (v.type() != type)
        fail(key, std::string("must be ") + (type == nlohmann::json::value_t::array ? "an array" : "an object") +
                      ", not " + typeName(v));
    read_.push_back(key);
    return v;
}

void ObjectReader::finish() const {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
        if (std::find(read_.begin(), read_.end(), it.key()) != read_.end()) continue;
        std::string best;
        std::size_t bestDistance = 1000;
        for (const std::string& k : read_) {
            const std::size_t d = editDistance(it.key(), k);
            if (d < bestDistance) {
                bestDistance = d;
                best = k;
            }
        }
        std::string msg = "unknown key";
        if (!best.empty()) msg += "; did you mean \"" + best + "\"?";
        if (!read_.empty()) {
            std::vector<std::string> valid(read_);
            std::sort(valid.begin(), valid.end());
            valid.erase(std::unique(valid.begin(), valid.end()), valid.end());
            msg += " (valid keys here: " + joinQuoted(valid) + ")";
        }
        fail(it.key(), msg);
    }
}

}  // namespace mmsim
