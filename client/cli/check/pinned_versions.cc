#include "pinned_versions.h"

namespace gearrattle::cli {

ServerVersions VersionsOf(const gearrattle::v1::DescribeResponse& describe) {
  return {describe.server_version(), describe.model_version(), describe.solver_version(),
          describe.sundials_version()};
}

Json VersionsJson(const ServerVersions& versions) {
  Json json = Json::object();
  json["model_version"] = versions.model;
  json["solver_version"] = versions.solver;
  json["sundials_version"] = versions.sundials;
  json["server_version"] = versions.server;
  return json;
}

ServerVersions VersionsFromJson(const Json& pinned) {
  const auto text = [&pinned](const char* key) {
    return pinned.is_object() && pinned.contains(key) && pinned[key].is_string()
               ? pinned[key].get<std::string>()
               : std::string();
  };
  return {text("server_version"), text("model_version"), text("solver_version"),
          text("sundials_version")};
}

std::vector<VersionDifference> CompareVersions(const ServerVersions& pinned,
                                               const ServerVersions& server) {
  std::vector<VersionDifference> differences;
  const auto differ = [](const std::string& a, const std::string& b) {
    return !a.empty() && a != b;
  };
  const auto text = [](const char* what, const std::string& a, const std::string& b,
                       const char* meaning) {
    return std::string(what) + " version differs: pinned '" + a + "', the server runs '" + b +
           "': " + meaning;
  };
  if (differ(pinned.model, server.model)) {
    differences.push_back(
        {true, text("model", pinned.model, server.model,
                    "results may differ by design; review them, then pin again (gearrattle pin)")});
  }
  if (differ(pinned.solver, server.solver)) {
    differences.push_back({false, text("solver", pinned.solver, server.solver,
                                       "results may move within their tolerances")});
  }
  if (differ(pinned.sundials, server.sundials)) {
    differences.push_back({false, text("SUNDIALS", pinned.sundials, server.sundials,
                                       "CVODE results may move within their tolerances")});
  }
  return differences;
}

}  // namespace gearrattle::cli
