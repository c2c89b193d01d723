// gearrattle: the command-line client of gearrattle-server. Parses the command line,
// runs one command and maps its failure to an exit code (exit_codes.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "commands/command.h"
#include "errors.h"
#include "exit_codes.h"
#include "number_parsing.h"
#include "output_stream.h"
#include "rpc_errors.h"

#ifndef GEARRATTLE_VERSION
#define GEARRATTLE_VERSION "unknown"
#endif

namespace gearrattle::cli {
namespace {

int RunCommandLine(CLI::App& app, const std::vector<Command>& commands, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    for (const Command& command : commands) {
      if (command.subcommand->parsed()) return command.run();
    }
    std::cerr << "error: no command given; one of: simulate, steady, sweep, orbit, continue, "
                 "lyapunov, bifurcation, gearbox, spectrum, check, pin, describe, health\n(see `gearrattle --help`)\n";
    return kExitUsage;
  } catch (const CLI::ParseError& error) {
    // --help and --version arrive here too, with exit code 0.
    const int code = app.exit(error);
    return code == 0 ? kExitSuccess : kExitUsage;
  } catch (const UsageError& error) {
    std::cerr << "error: " << error.what() << "\n(see `gearrattle --help`)\n";
    return kExitUsage;
  } catch (const RpcFailure& failure) {
    std::cerr << "error: " << failure.what() << " failed: " << DescribeRpcStatus(failure.status())
              << '\n';
    return kExitServer;
  } catch (const OutputError& error) {
    std::cerr << "error: " << error.what() << '\n';
    return kExitOutput;
  } catch (const std::exception& error) {
    std::cerr << "error: " << error.what() << '\n';
    return kExitServer;
  }
}

int Main(int argc, char** argv) {
  CLI::App app{"gearrattle: client of the GearRattle gear-rattle simulation service"};
  app.footer(std::string("\n") + kExitCodeHelp +
             "\nEnvironment: GEARRATTLE_SERVER is the default --server, GEARRATTLE_TOKEN the "
             "default bearer token.\n"
             "Run `gearrattle COMMAND --help` for a command's flags; docs/cli.md has the rest.");
  app.set_version_flag("--version", std::string("gearrattle ") + GEARRATTLE_VERSION);
  // At most one command; with none, the help says which exist (CLI11's own "A subcommand
  // is required" would hide an unknown command's name).
  app.require_subcommand(0, 1);
  // Global flags are accepted after the command name too: `gearrattle steady --server X`.
  app.fallthrough();

  GlobalOptions global;
  app.add_option("--server", global.server,
                 "gRPC target: HOST:PORT, A:P,B:Q (several replicas), dns:///NAME:PORT; "
                 "calls are balanced round_robin")
      ->envname("GEARRATTLE_SERVER")
      ->capture_default_str()
      ->type_name("TARGET");
  app.add_option_function<std::string>(
         "--timeout",
         [&global](const std::string& text) {
           const double seconds = ParseFiniteDouble("--timeout", text);
           if (!(seconds > 0.0)) {
             throw UsageError("--timeout = " + text + " is outside the allowed range (0, inf) s");
           }
           global.timeout_s = seconds;
         },
         "RPC deadline in seconds (default: none for the streaming commands simulate, sweep, "
         "continue and bifurcation; 60 for the others)")
      ->type_name("SECONDS");
  AddAccessFlags(&app, &global);

  const std::vector<Command> commands = {
      AddSimulateCommand(&app, &global), AddSteadyCommand(&app, &global),
      AddSweepCommand(&app, &global),    AddCheckCommand(&app, &global),
      AddPinCommand(&app, &global),
      AddDescribeCommand(&app, &global), AddHealthCommand(&app, &global),
      AddOrbitCommand(&app, &global),    AddContinueCommand(&app, &global),
      AddLyapunovCommand(&app, &global), AddBifurcationCommand(&app, &global),
      AddGearboxCommand(&app, &global), AddSpectrumCommand(&app, &global),
      AddDrivelineCommand(&app, &global),
  };

  int code = RunCommandLine(app, commands, argc, argv);
  // Every command checks its own output as it goes; this catches what remains in stdout's
  // buffer (tables, --help), so that no exit status claims output that was lost.
  if (code != kExitOutput) {
    try {
      RequireWritten(std::cout, "stdout");
    } catch (const OutputError& error) {
      std::cerr << "error: " << error.what() << '\n';
      code = kExitOutput;
    }
  }
  return code;
}

}  // namespace
}  // namespace gearrattle::cli

int main(int argc, char** argv) { return gearrattle::cli::Main(argc, argv); }
