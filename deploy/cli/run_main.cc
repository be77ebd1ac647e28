#include "deploy/cli/run_main.h"

#include <cstdio>
#include <exception>

#include "deploy/cli/flag_parser.h"

namespace evolve {

int RunMain(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "%s: error: an exception of unknown type\n", program.c_str());
    return 1;
  }
}

}  // namespace evolve
