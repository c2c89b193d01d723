// Every subcommand registers itself on the top-level app and hands back how to run it
// once the command line is parsed. Options live in state owned by the runner, so each
// command file is self-contained: flags, request, output.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "../connection.h"

namespace gearrattle::cli {

struct Command {
  CLI::App* subcommand = nullptr;
  std::function<int()> run;  // returns the exit code; throws UsageError or RpcFailure
};

Command AddSimulateCommand(CLI::App* app, const GlobalOptions* global);
Command AddSteadyCommand(CLI::App* app, const GlobalOptions* global);
Command AddSweepCommand(CLI::App* app, const GlobalOptions* global);
Command AddCheckCommand(CLI::App* app, const GlobalOptions* global);
Command AddPinCommand(CLI::App* app, const GlobalOptions* global);
Command AddDescribeCommand(CLI::App* app, const GlobalOptions* global);
Command AddHealthCommand(CLI::App* app, const GlobalOptions* global);
Command AddOrbitCommand(CLI::App* app, const GlobalOptions* global);
Command AddContinueCommand(CLI::App* app, const GlobalOptions* global);
Command AddLyapunovCommand(CLI::App* app, const GlobalOptions* global);
Command AddBifurcationCommand(CLI::App* app, const GlobalOptions* global);
Command AddGearboxCommand(CLI::App* app, const GlobalOptions* global);
Command AddSpectrumCommand(CLI::App* app, const GlobalOptions* global);
Command AddDrivelineCommand(CLI::App* app, const GlobalOptions* global);

}  // namespace gearrattle::cli
