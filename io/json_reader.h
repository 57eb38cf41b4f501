#pragma once
// Strict, typed reading of one JSON object of a scene. Every key read is recorded, with its
// resolved value (defaults filled in), into a second object: the resolved scene that `mmsim
// check` prints and the caches store. finish() rejects any key nobody read, naming its JSON
// path and the nearest valid key.
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/parameters.h"

namespace mmsim {

/// Levenshtein distance, for "did you mean" hints.
std::size_t editDistance(const std::string& a, const std::string& b);

class ObjectReader {
public:
    /// `path` is the JSON path of the object ("simulation", "sources[0]"); `resolved` receives
    /// the values read.
    ObjectReader(const nlohmann::json& object, std::string path, nlohmann::json& resolved);

    bool has(const std::string& key) const { return object_.contains(key); }

    double number(const std::string& key, Range range);
    double number(const std::string& key, double fallback, Range range);
    int integer(const std::string& key, Range range);
    int integer(const std::string& key, int fallback, Range range);
    bool boolean(const std::string& key, bool fallback);
    std::string string(const std::string& key);
    std::string string(const std::string& key, const std::string& fallback);
    /// One of `allowed`, with an error listing them otherwise.
    std::string choice(const std::string& key, const std::vector<std::string>& allowed);
    std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed);
    std::array<double, 3> vec3(const std::string& key, Range range = Range::any());
    std::array<double, 3> vec3(const std::string& key, std::array<double, 3> fallback, Range range = Range::any());
    /// A list of strings from `allowed`; `fallback` when the key is absent.
    std::vector<std::string> stringList(const std::string& key, const std::vector<std::string>& allowed,
                                        const std::vector<std::string>& fallback = {});

    /// Reads a declared key into `values`: its type, default (or computed default) and range.
    void read(const ParameterSpec& spec, ParameterValues& values);
    /// A fractions key: an object of names from spec.choices to numbers in [0, 1] that sum to 1,
    /// stored as "key.name"; nothing where the key is absent.
    void fractions(const ParameterSpec& spec, ParameterValues& values);

    /// The raw value of a nested object or array, marked as read; its reader is the caller's.
    const nlohmann::json& child(const std::string& key, nlohmann::json::value_t type);
    std::string childPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
    /// Marks an optional key that is absent as valid, for finish()'s nearest-key hint.
    void known(const std::string& key) { read_.push_back(key); }

    /// Throws for the first key that was never read.
    void finish() const;

private:
    const nlohmann::json& require(const std::string& key) const;
    [[noreturn]] void fail(const std::string& key, const std::string& what) const;
    double checkedNumber(const std::string& key, const nlohmann::json& v, Range range) const;

    const nlohmann::json& object_;
    std::string path_;
    nlohmann::json& resolved_;
    std::vector<std::string> read_;
};

/// "scene error" helper: InvalidScene with "<path>: <what>".
[[noreturn]] void sceneError(const std::string& path, const std::string& what);

}  // namespace mmsim
