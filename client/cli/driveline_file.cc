#include "driveline_file.h"

#include "json_file.h"
#include "message_json.h"

namespace gearrattle::cli {

gearrattle::v1::DrivelineSpec DrivelineSpecFromFile(const std::string& path, const std::string& flag) {
  gearrattle::v1::DrivelineSpec spec;
  MessageFromJson(ReadJsonFile(path, flag), &spec, path);
  return spec;
}

}  // namespace gearrattle::cli
