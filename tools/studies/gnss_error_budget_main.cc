// gnss_error_budget SCENARIO.yaml: prints the TDCP double-difference error
// budget of the emulator for a scenario (see tools/gnss_quality/error_budget.h).
#include <cstdio>
#include <iostream>

#include "sensors/common/error.h"
#include "tools/gnss_quality/error_budget.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::cout << "usage: gnss_error_budget SCENARIO.yaml\n"
                 "Prints the RMS and maximum of the between-epoch, between-satellite L1 phase double\n"
                 "difference residual with every error off, each error model on by itself, and all on.\n";
    return argc == 2 ? 0 : 2;
  }
  try {
    const auto s = gvo::tools::LoadScenario(argv[1]);
    std::cout << gvo::tools::FormatErrorBudget(gvo::tools::TdcpErrorBudget(s));
    return 0;
  } catch (const gvo::InputError& e) {
    std::cerr << "gnss_error_budget: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gnss_error_budget: internal error: " << e.what() << "\n";
    return 1;
  }
}
