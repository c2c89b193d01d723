#include "gearbox_json.h"

#include <utility>

#include "json_output.h"
#include "result_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

Json GearLineJson(const v1::GearResult& gear, Json params) {
  Json json = Json::object();
  json["index"] = gear.index();
  json["name"] = gear.name();
  json["valid"] = !gear.has_invalid();
  if (gear.has_invalid()) {
    json["violations"] = ViolationsJson(gear.invalid());
  } else {
    AddFlatFields(gear.result(), &json);
    json["cache_key"] = gear.cache_key();
    json["cache_hit"] = gear.cache_hit();
    json["resolved"] = FlatJson(gear.model());
  }
  if (!params.is_null()) json["params"] = std::move(params);
  return json;
}

Json GearboxTotalJson(const v1::GearboxTotal& total) {
  Json json = Json::object();
  json["total"] = true;
  AddFlatFields(total, &json);
  return json;
}

}  // namespace gearrattle::cli
