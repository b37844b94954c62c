#include "unidiff/io/json_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "unidiff/common/error.hpp"
#include "unidiff/io/atomic_write.hpp"

namespace unidiff {

Json readJsonFile(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name, "file not found");
  std::ifstream in(file);
  if (!in) throw InputError(name, "cannot open for reading");
  std::stringstream buf;
  buf << in.rdbuf();
  try {
    return Json::parse(buf.str());
  } catch (const Json::parse_error& e) {
    throw InputError(name, std::string("not valid JSON (") + e.what() + ")");
  }
}

void writeJsonFileAtomic(const std::filesystem::path& file, const Json& doc) {
  writeAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::trunc);
    out << doc.dump(2) << '\n';
    out.flush();
    return static_cast<bool>(out);
  });
}

void requireTypeVersion(const Json& doc, const std::string& type, int version, const std::string& input) {
  if (!doc.is_object()) throw InputError(input, "expected a JSON object");
  const std::string got = requireString(doc, "type", input);
  if (got != type) throw InputError(input, "type is '" + got + "', expected '" + type + "'");
  const Json& v = requireKey(doc, "version", input);
  if (!v.is_number_integer() || v.get<int>() != version) {
    throw InputError(input, "version is " + v.dump() + ", this build reads version " + std::to_string(version));
  }
}

const Json& requireKey(const Json& doc, const std::string& key, const std::string& input) {
  if (!doc.is_object()) throw InputError(input, "expected a JSON object");
  auto it = doc.find(key);
  if (it == doc.end() || it->is_null()) throw InputError(input, "missing required field '" + key + "'");
  return *it;
}

double requireNumber(const Json& doc, const std::string& key, const std::string& input) {
  const Json& v = requireKey(doc, key, input);
  if (!v.is_number()) throw InputError(input, "field '" + key + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(input, "field '" + key + "' is not finite");
  return d;
}

std::string requireString(const Json& doc, const std::string& key, const std::string& input) {
  const Json& v = requireKey(doc, key, input);
  if (!v.is_string()) throw InputError(input, "field '" + key + "' must be a string");
  return v.get<std::string>();
}

Eigen::Matrix4d requireMatrix4(const Json& doc, const std::string& key, const std::string& input) {
  const Json& v = requireKey(doc, key, input);
  const std::string err = "field '" + key + "' must be a 4x4 matrix (4 rows of 4 numbers)";
  if (!v.is_array() || v.size() != 4) throw InputError(input, err);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const Json& row = v[static_cast<size_t>(r)];
    if (!row.is_array() || row.size() != 4) throw InputError(input, err);
    for (int c = 0; c < 4; ++c) {
      const Json& x = row[static_cast<size_t>(c)];
      if (!x.is_number()) throw InputError(input, err);
      m(r, c) = x.get<double>();
    }
  }
  return m;
}

Eigen::VectorXd requireVector(const Json& doc, const std::string& key, const std::string& input, int n) {
  const Json& v = requireKey(doc, key, input);
  const std::string err = "field '" + key + "' must be a list of " + std::to_string(n) + " numbers";
  if (!v.is_array() || static_cast<int>(v.size()) != n) throw InputError(input, err);
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    const Json& x = v[static_cast<size_t>(i)];
    if (!x.is_number() || !std::isfinite(x.get<double>())) throw InputError(input, err);
    out[i] = x.get<double>();
  }
  return out;
}

Json matrix4ToJson(const Eigen::Matrix4d& m) {
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

}  // namespace unidiff
