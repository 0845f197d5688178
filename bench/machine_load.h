#pragma once
// What else this machine is doing while a benchmark runs: /proc/loadavg's 1, 5 and 15 minute load
// averages and the CPUs online. Wall times on a shared 2-core machine move by up to 30 % with
// other work (a build, a CI run), so the figures are printed next to the times they explain.
#include <unistd.h>

#include <fstream>
#include <string>

namespace dynremesh::bench {

// "1.15 1.98 2.59 (2 CPUs online)", or "unknown" where /proc/loadavg cannot be read.
inline std::string machine_load() {
  std::ifstream la("/proc/loadavg");
  std::string l1, l5, l15;
  if (!(la >> l1 >> l5 >> l15)) return "unknown";
  return l1 + " " + l5 + " " + l15 + " (" + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) +
         " CPUs online)";
}

}  // namespace dynremesh::bench
