#include "solver/parameters.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mmsim {

std::string formatNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

bool Range::contains(double v) const {
    if (!std::isfinite(v)) return false;
    const bool aboveLo = loOpen ? v > lo : v >= lo;
    const bool belowHi = hiOpen ? v < hi : v <= hi;
    return aboveLo && belowHi;
}

std::string Range::describe() const {
    const bool noLo = lo <= -1e299, noHi = hi >= 1e299;
    if (noLo && noHi) return "finite";
    if (noHi) return std::string(loOpen ? "> " : ">= ") + formatNumber(lo);
    if (noLo) return std::string(hiOpen ? "< " : "<= ") + formatNumber(hi);
    return std::string("in ") + (loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) + (hiOpen ? ")" : "]");
}

double ParameterValues::number(const std::string& key) const {
    const auto it = numbers_.find(key);
    if (it == numbers_.end()) throw std::logic_error("scene parameter '" + key + "' was not read");
    return it->second;
}

std::map<std::string, double> ParameterValues::fractions(const std::string& key) const {
    std::map<std::string, double> out;
    const std::string prefix = key + ".";
    for (auto it = numbers_.lower_bound(prefix); it != numbers_.end() && it->first.compare(0, prefix.size(), prefix) == 0; ++it)
        out[it->first.substr(prefix.size())] = it->second;
    return out;
}

const std::string& ParameterValues::choice(const std::string& key) const {
    const auto it = strings_.find(key);
    if (it == strings_.end()) throw std::logic_error("scene parameter '" + key + "' was not read");
    return it->second;
}

bool ParameterSpec::appliesTo(const std::string& kind) const {
    if (kinds.empty()) return true;
    for (const std::string& k : kinds)
        if (k == kind) return true;
    return false;
}

std::string ParameterSpec::describeDefault() const {
    if (required) return "required";
    if (hasComputedDefault()) return computedDefaultText;
    switch (type) {
        case ParameterType::Boolean: return fallback != 0.0 ? "true" : "false";
        case ParameterType::Choice: return "`" + fallbackChoice + "`";
        case ParameterType::Fractions: return fallbackChoice;
        default: return formatNumber(fallback);
    }
}

std::string ParameterSpec::describeAllowed() const {
    if (type == ParameterType::Boolean) return "true or false";
    if (type == ParameterType::Fractions) return "{material: fraction}, each in [0, 1], summing to 1";
    if (type == ParameterType::Choice) {
        std::string s;
        for (const std::string& c : choices) s += (s.empty() ? "`" : ", `") + c + "`";
        return s;
    }
    return range.describe() + (type == ParameterType::Integer ? ", integer" : "");
}

ParameterSpec numberKey(std::string key, std::string unit, double fallback, Range range, std::string meaning) {
    ParameterSpec s;
    s.key = std::move(key);
    s.unit = std::move(unit);
    s.fallback = fallback;
    s.range = range;
    s.meaning = std::move(meaning);
    return s;
}

ParameterSpec requiredNumberKey(std::string key, std::string unit, Range range, std::string meaning) {
    ParameterSpec s = numberKey(std::move(key), std::move(unit), 0.0, range, std::move(meaning));
    s.required = true;
    return s;
}

ParameterSpec booleanKey(std::string key, bool fallback, std::string meaning) {
    ParameterSpec s;
    s.key = std::move(key);
    s.type = ParameterType::Boolean;
    s.fallback = fallback ? 1.0 : 0.0;
    s.meaning = std::move(meaning);
    return s;
}

ParameterSpec choiceKey(std::string key, std::string fallback, std::vector<std::string> choices, std::string meaning) {
    ParameterSpec s;
    s.key = std::move(key);
    s.type = ParameterType::Choice;
    s.fallbackChoice = std::move(fallback);
    s.choices = std::move(choices);
    s.meaning = std::move(meaning);
    return s;
}

ParameterSpec fractionsKey(std::string key, std::string fallbackText, std::string meaning) {
    ParameterSpec s;
    s.key = std::move(key);
    s.type = ParameterType::Fractions;
    s.fallbackChoice = std::move(fallbackText);
    s.meaning = std::move(meaning);
    return s;
}

ParameterSpec forKinds(ParameterSpec spec, std::vector<std::string> kinds) {
    spec.kinds = std::move(kinds);
    return spec;
}

}  // namespace mmsim
