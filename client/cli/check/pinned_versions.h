// The server versions a reference was pinned with (the "pinned" object `pin` writes),
// and what `check` says when the server it runs against has others: a different model
// version means the results may differ by design (review them, then pin again); a
// different solver or SUNDIALS version may move results within their tolerances.
#pragma once

#include <string>
#include <vector>

#include "../cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

struct ServerVersions {
  std::string server;
  std::string model;
  std::string solver;
  std::string sundials;
};

ServerVersions VersionsOf(const gearrattle::v1::DescribeResponse& describe);

// {"model_version", "solver_version", "sundials_version", "server_version"}.
Json VersionsJson(const ServerVersions& versions);
// The same back; missing keys read as empty (nothing pinned).
ServerVersions VersionsFromJson(const Json& pinned);

struct VersionDifference {
  bool model;        // the model version differs (results may differ by design)
  std::string text;  // the warning, one line
};

// What differs between the pinned versions and the server's; nothing for a version the
// reference does not pin.
std::vector<VersionDifference> CompareVersions(const ServerVersions& pinned,
                                               const ServerVersions& server);

}  // namespace gearrattle::cli
