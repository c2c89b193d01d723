#include "tolerance_listing.h"

#include <map>
#include <string>
#include <vector>

#include "result_kind.h"

namespace gearrattle::cli {

namespace {

void PrintRules(const std::vector<ToleranceRule>& rules, const std::string& indent,
                std::ostream& out) {
  for (const ToleranceRule& rule : rules) {
    out << indent << rule.FieldsDescription() << ": " << rule.Description() << '\n'
        << indent << "    " << rule.reason << '\n';
  }
}

}  // namespace

void PrintDefaultTolerances(std::ostream& out) {
  // Kinds that share a table (steady, sweep, orbit, a gearbox's gears) print it once.
  std::map<const std::vector<ToleranceRule>*, const char*> printed;
  for (const ResultKind& kind : ResultKinds()) {
    out << kind.name << (kind.has_rows() ? std::string(" (each ") + kind.row_noun + ")" : "");
    const auto [first, is_new] = printed.emplace(&kind.tolerances(), kind.name);
    if (is_new) {
      out << ":\n";
      PrintRules(kind.tolerances(), "  ", out);
    } else {
      out << ": as " << first->second << '\n';
    }
    if (kind.summary_tolerances != nullptr) {
      out << "  the total line:\n";
      PrintRules(kind.summary_tolerances(), "    ", out);
    }
    if (kind.at_event != nullptr) {
      out << "  at an event point: every numeric bound x" << BranchEventWidening().factor << '\n'
          << "      " << BranchEventWidening().reason << '\n';
    }
    if (kind.not_yet != nullptr) out << "  (not yet re-run: " << kind.not_yet << ")\n";
    out << '\n';
  }
  out << "A tolerance in the reference file replaces the default of its field: a number "
         "(absolute), {\"abs\": x, \"rel\": y} (the larger bound) or \"exact\".\n";
}

}  // namespace gearrattle::cli
