// Subcommands of the uavarena binary. Each parses its options (cli/options.h), validates,
// calls the layers below and prints. Each returns the process exit code; bad input throws
// UsageError or FileError, which main turns into a message and exit code 2.
#pragma once

#include <string>

namespace uavarena::cli {

int cmd_orca(int argc, char** argv);
int cmd_simulate(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_train(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_trajectory(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_tune(int argc, char** argv);
// Whether `key` is one of tune's own config keys (tune.*).
bool is_tune_key(const std::string& key);
int cmd_impact(int argc, char** argv);
int cmd_robustness(int argc, char** argv);
int cmd_h2h(int argc, char** argv);
int cmd_league(int argc, char** argv);
int cmd_exploit(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_info(int argc, char** argv);

}  // namespace uavarena::cli
