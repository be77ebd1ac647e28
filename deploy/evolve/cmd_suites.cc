// evolve suites: the benchmark's suites, tasks, instructions and max steps.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "actor/sim/suites.h"
#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/commands.h"

namespace evolve::cli {

int Suites(int argc, char** argv) {
  FlagParser flags("evolve suites", "List the benchmark suites, their tasks, instructions and max steps.");
  flags.AddSwitch("json", "print JSON instead of a table");
  if (!flags.Parse(argc, argv)) return 0;
  if (flags.Switch("json")) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : AllSuites()) {
      nlohmann::json js = {{"name", s.name}, {"description", s.description}, {"max_steps", s.max_steps}};
      js["tasks"] = nlohmann::json::array();
      for (const auto& t : s.tasks)
        js["tasks"].push_back({{"index", t.index}, {"name", t.name}, {"instruction", t.instruction}, {"max_steps", t.max_steps}});
      out.push_back(js);
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& s : AllSuites()) {
    std::printf("%s (max steps %d): %s\n", s.name.c_str(), s.max_steps, s.description.c_str());
    for (const auto& t : s.tasks) std::printf("  %d  %s\n", t.index, t.instruction.c_str());
  }
  return 0;
}

}  // namespace evolve::cli
