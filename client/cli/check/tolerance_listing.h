// `gearrattle check --list-tolerances`: every kind's default tolerances, in the order
// they are tried, each with its reason: the table docs/cli.md quotes.
#pragma once

#include <ostream>

namespace gearrattle::cli {

void PrintDefaultTolerances(std::ostream& out);

}  // namespace gearrattle::cli
