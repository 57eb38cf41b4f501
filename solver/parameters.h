#pragma once
// Scene keys as data: a module declares each key it reads (type, unit, default, allowed
// values, the material kinds it applies to, what it means), the strict scene reader reads
// exactly the declared keys, and configs/README.md's tables are printed from the same
// declarations (`mmsim keys`), so that documentation and parser cannot drift apart.
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace mmsim {

/// A number as scene errors and docs print it: the shortest form that reads back ("0.05", "1e-09").
std::string formatNumber(double v);

/// An allowed interval, printed in error messages and docs ("> 0", "in [0, 90)").
struct Range {
    double lo = -1e300, hi = 1e300;
    bool loOpen = false, hiOpen = false;
    static Range positive() { return {0.0, 1e300, true, false}; }
    static Range nonNegative() { return {0.0, 1e300, false, false}; }
    static Range any() { return {}; }
    static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
    static Range open(double lo, double hi) { return {lo, hi, true, true}; }
    bool contains(double v) const;
    std::string describe() const;
};

/// The values one scene object (a material, a source, a boundary) resolved to, by key. Numbers,
/// integers and booleans (0 or 1) are numbers; choices are strings; a fractions key's entries are
/// numbers under "key.name".
class ParameterValues {
public:
    bool has(const std::string& key) const { return numbers_.count(key) || strings_.count(key); }
    double number(const std::string& key) const;
    bool flag(const std::string& key) const { return number(key) != 0.0; }
    const std::string& choice(const std::string& key) const;
    void setNumber(const std::string& key, double v) { numbers_[key] = v; }
    void setChoice(const std::string& key, const std::string& v) { strings_[key] = v; }
    /// The entries of a fractions key, by name; empty where it was not given.
    std::map<std::string, double> fractions(const std::string& key) const;

private:
    std::map<std::string, double> numbers_;
    std::map<std::string, std::string> strings_;
};

/// Fractions: an object of the scene's material names to numbers in [0, 1] that sum to 1
/// (a source's concentrations); optional, with no default.
enum class ParameterType { Number, Integer, Boolean, Choice, Fractions };

struct ParameterSpec {
    std::string key;
    ParameterType type = ParameterType::Number;
    std::string unit;                 // SI; empty for dimensionless
    bool required = false;
    double fallback = 0.0;            // default of a number, integer or boolean (1 = true)
    std::string fallbackChoice;       // default of a choice
    Range range = Range::any();
    std::vector<std::string> choices;
    std::vector<std::string> kinds;   // material kinds it applies to; empty: every kind
    std::string meaning;              // one or two sentences, for configs/README.md
    /// A default computed from the material's other keys (return_mapping: cohesion == 0), with
    /// its wording for the docs; computedChoice is a choice's. Keys without one are read first.
    std::function<double(const ParameterValues&)> computedDefault;
    std::function<std::string(const ParameterValues&)> computedChoice;
    std::string computedDefaultText;
    bool hasComputedDefault() const { return bool(computedDefault) || bool(computedChoice); }

    bool appliesTo(const std::string& kind) const;
    /// "required", "0.05", "`sph`", or the computed default's wording.
    std::string describeDefault() const;
    /// "> 0", "`sph`, `quadratic_fit`", "true or false".
    std::string describeAllowed() const;
};

/// Builders that keep declarations short and readable.
ParameterSpec numberKey(std::string key, std::string unit, double fallback, Range range, std::string meaning);
ParameterSpec requiredNumberKey(std::string key, std::string unit, Range range, std::string meaning);
ParameterSpec booleanKey(std::string key, bool fallback, std::string meaning);
ParameterSpec choiceKey(std::string key, std::string fallback, std::vector<std::string> choices, std::string meaning);
ParameterSpec fractionsKey(std::string key, std::string fallbackText, std::string meaning);
/// The same declaration, limited to some material kinds.
ParameterSpec forKinds(ParameterSpec spec, std::vector<std::string> kinds);

}  // namespace mmsim
