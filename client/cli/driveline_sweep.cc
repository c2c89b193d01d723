#include "driveline_sweep.h"

#include <algorithm>
#include <iostream>
#include <map>
#include <vector>

#include "driveline_answer.h"
#include "errors.h"
#include "exit_codes.h"
#include "json_output.h"
#include "output_stream.h"
#include "server_calls.h"
#include "text_table.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

std::string Cell(double value) { return FormatForReading(value, 4); }

bool HasOuter(const v1::SweepRequest& request) { return !request.outer().system_parameter().empty(); }

Json PointJson(const v1::SweepPoint& p, bool outer) {
  Json out = Json::object();
  out["index"] = p.index();
  out["value"] = p.inner_value();
  if (outer) {
    out["outer_index"] = p.outer_index();
    out["outer_value"] = p.outer_value();
  }
  if (p.has_invalid()) {
    Json violations = Json::array();
    for (const v1::FieldViolation& v : p.invalid().violations()) {
      violations.push_back({{"field", v.field()}, {"description", v.description()}});
    }
    out["invalid"] = violations;
    return out;
  }
  AddDrivelineOutcome(p.system_result(), &out);
  out["cache_key"] = p.cache_key();
  out["driveline"] = Printed(p.driveline_result());
  return out;
}

std::string OutcomeCell(const v1::SystemSteadyResult& r) {
  if (r.converged()) return "period " + std::to_string(r.multiplicity()) + (r.stable() ? "" : " unstable");
  return r.averaged_periods() > 0 ? "averaged" : SteadyOutcomeName(r.outcome());
}

void PrintTable(const v1::SweepRequest& request, const std::map<std::uint64_t, v1::SweepPoint>& points,
                std::ostream& out) {
  const bool outer = HasOuter(request);
  std::vector<std::string> header;
  if (outer) header.push_back(request.outer().system_parameter());
  for (const char* column : {"outcome", "rattle index (dB)", "impact power (W)"}) header.push_back(column);
  header.insert(header.begin() + (outer ? 1 : 0), request.inner().system_parameter());
  // The contacts' names from a point that has them all (a point that failed has none:
  // its driveline_result is empty).
  const v1::SweepPoint* named = nullptr;
  for (const auto& [index, p] : points) {
    if (named == nullptr || p.driveline_result().contacts_size() > named->driveline_result().contacts_size()) {
      named = &p;
    }
  }
  if (named != nullptr) {
    for (const v1::DrivelineContactResult& c : named->driveline_result().contacts()) header.push_back(c.name() + " (dB)");
  }
  TextTable table(header);
  for (const auto& [index, p] : points) {
    std::vector<std::string> row;
    if (outer) row.push_back(Cell(p.outer_value()));
    row.push_back(Cell(p.inner_value()));
    if (p.has_invalid()) {
      row.push_back("invalid: " + p.invalid().violations(0).field());
      table.AddRow(row);
      continue;
    }
    row.push_back(OutcomeCell(p.system_result()));
    row.push_back(Cell(p.driveline_result().rattle_index()));
    row.push_back(Cell(p.driveline_result().impact_energy_rate_w()));
    for (const v1::DrivelineContactResult& c : p.driveline_result().contacts()) row.push_back(Cell(c.rattle_index()));
    table.AddRow(row);
  }
  table.Print(out);
}

}  // namespace

v1::Continuation ParseContinuation(const std::string& name) {
  if (name == "none") return v1::CONTINUATION_NONE;
  if (name == "forward") return v1::CONTINUATION_FORWARD;
  if (name == "backward") return v1::CONTINUATION_BACKWARD;
  throw UsageError("--continuation = '" + name + "' is not one of: none, forward, backward");
}

int RunDrivelineSweepRequest(const v1::SweepRequest& request, bool json, const GlobalOptions& global) {
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  auto reader = stub->Sweep(&context, request);
  std::map<std::uint64_t, v1::SweepPoint> points;  // in index order (they come as they finish)
  v1::SweepPoint point;
  while (reader->Read(&point)) points[point.index()] = point;
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Sweep on " + global.server, status);
  if (json) {
    for (const auto& [index, p] : points) std::cout << PointJson(p, HasOuter(request)).dump() << '\n';
  } else {
    PrintTable(request, points, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  int rejected = 0, failed = 0;
  for (const auto& [index, p] : points) {
    if (p.has_invalid()) ++rejected;
    const v1::SteadyOutcome outcome = p.system_result().outcome();
    if (outcome == v1::STEADY_OUTCOME_SOLVER_FAILURE || outcome == v1::STEADY_OUTCOME_CANCELLED) ++failed;
  }
  if (rejected > 0) std::cerr << "error: the driveline rejected the values of " << rejected << " point(s); see their \"invalid\"\n";
  if (failed > 0) std::cerr << "error: the server could not compute " << failed << " point(s)\n";
  return rejected + failed > 0 ? kExitServer : kExitSuccess;
}

}  // namespace gearrattle::cli
