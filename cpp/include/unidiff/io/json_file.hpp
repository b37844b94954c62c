#pragma once
// Reading JSON inputs with errors that name the file and the field, and
// writing JSON outputs atomically (temporary file + rename).
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace unidiff {

using Json = nlohmann::json;

/// Parses a JSON file; throws InputError("<file>", "...") when it is missing or not JSON.
Json readJsonFile(const std::filesystem::path& file);

/// Writes `doc` to `file` whole or not at all: a temporary file in the same
/// folder, flushed, then renamed over `file`. Throws InputError naming the file.
void writeJsonFileAtomic(const std::filesystem::path& file, const Json& doc);

/// Checks `doc["type"] == type` and `doc["version"] == version`.
void requireTypeVersion(const Json& doc, const std::string& type, int version, const std::string& input);

/// A field that must exist; throws InputError naming input and field.
const Json& requireKey(const Json& doc, const std::string& key, const std::string& input);
/// A number field; throws InputError when missing or not a finite number.
double requireNumber(const Json& doc, const std::string& key, const std::string& input);
/// A string field.
std::string requireString(const Json& doc, const std::string& key, const std::string& input);
/// A 4x4 matrix given as 4 rows of 4 numbers.
Eigen::Matrix4d requireMatrix4(const Json& doc, const std::string& key, const std::string& input);
/// A vector of `n` numbers.
Eigen::VectorXd requireVector(const Json& doc, const std::string& key, const std::string& input, int n);

/// A 4x4 matrix as a nested list of 4 rows.
Json matrix4ToJson(const Eigen::Matrix4d& m);

}  // namespace unidiff
