#include "json_file.h"

#include <fstream>

#include "errors.h"

namespace gearrattle::cli {

Json ReadJsonFile(const std::string& path, const std::string& flag) {
  std::ifstream in(path);
  if (!in) throw UsageError(flag + " " + path + ": cannot be read");
  Json json = Json::parse(in, nullptr, false);
  if (json.is_discarded()) throw UsageError(flag + " " + path + ": not valid JSON");
  return json;
}

}  // namespace gearrattle::cli
