#include "system_table.h"

#include <cmath>
#include <string>

#include "json_output.h"
#include "text_table.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

// A coupled system: the result, then a line per coordinate and per clearance.
void PrintSystemSteadyTable(const v1::SteadyStateResponse& response, std::ostream& out) {
  const v1::SystemSteadyResult& r = response.system_result();
  TextTable table({"quantity", "value", "unit"});
  table.AddRow({"outcome", SteadyOutcomeName(r.outcome()), ""});
  table.AddRow({"periods to converge", std::to_string(r.periods_to_converge()), ""});
  table.AddRow({"multiplicity (k)", std::to_string(r.multiplicity()), "periods"});
  table.AddRow({"stable", r.stable() ? "yes" : "no", ""});
  table.AddRow({"grazing", r.grazing() ? "yes" : "no", ""});
  if (r.floquet_log_moduli_size() > 0) {
    table.AddRow({"largest |multiplier|", FormatForReading(std::exp(r.floquet_log_moduli(0))), ""});
  }
  table.AddRow({"input power", FormatForReading(r.input_power_w()), "user units"});
  table.AddRow({"dissipated power", FormatForReading(r.dissipated_power_w()), "user units"});
  table.AddRow({"cache hit", response.cache_hit() ? "yes" : "no", ""});
  table.AddRow({"cache key", response.cache_key(), ""});
  table.AddRow({"wall time", FormatForReading(r.wall_time_s(), 3), "s"});
  table.Print(out);
  TextTable coordinates({"coordinate", "max", "min", "rms", "|Q_1|"});
  for (const v1::SystemCoordinateResult& c : r.coordinates()) {
    coordinates.AddRow({c.name(), FormatForReading(c.max()), FormatForReading(c.min()),
                        FormatForReading(c.rms()),
                        c.fourier_amplitudes_size() > 1 ? FormatForReading(c.fourier_amplitudes(1))
                                                        : ""});
  }
  out << '\n';
  coordinates.Print(out);
  if (r.clearances_size() > 0) {
    TextTable clearances({"clearance", "entries upper", "entries lower", "contact upper",
                          "contact lower", "impact rate", "impact v rms"});
    for (const v1::SystemClearanceResult& c : r.clearances()) {
      clearances.AddRow({c.name(), std::to_string(c.entries_upper()),
                         std::to_string(c.entries_lower()),
                         FormatForReading(c.contact_fraction_upper()),
                         FormatForReading(c.contact_fraction_lower()),
                         FormatForReading(c.impact_rate_hz()),
                         FormatForReading(c.impact_velocity_rms())});
    }
    out << '\n';
    clearances.Print(out);
  }
  if (!r.message().empty()) out << "message: " << r.message() << '\n';
}

}  // namespace gearrattle::cli
