#pragma once
// Test helper: runs build/mrsim and captures its exit code, stdout and stderr.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <filesystem>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace mrsim::experiments::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// Runs a shell command line; stderr goes through a file of this process's
// own (ctest runs tests in parallel processes).
inline CliRun Shell(const std::string& command) {
  const std::string err_file = ::testing::TempDir() + "/mrsim_cli_err_" + std::to_string(getpid()) + ".txt";
  const std::string cmd = command + " 2>" + err_file;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

// Runs `build/mrsim ARGS`.
inline CliRun Mrsim(const std::string& args) { return Shell(std::string(MRSIM_BINARY_DIR) + "/mrsim " + args); }

// Writes text to a temporary file of this process and returns its path.
inline std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

// A CSV file with a header row, one map (column -> field) per row; missing
// trailing fields are empty.
inline std::vector<std::map<std::string, std::string>> ReadCsv(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    size_t i = 0;
    for (std::string c; i < head.size(); ++i) {
      if (!std::getline(ls, c, ',')) c.clear();
      row[head[i]] = c;
    }
    rows.push_back(row);
  }
  return rows;
}

// A 1.2 m arena, one e-puck 0.35 m from a target it reaches at t_d = 4 s
// (heading 0), and `models` (SDF <model> elements) besides.
inline std::string TinyRendezvousWorld(const std::string& models = "") {
  return std::string(R"(<?xml version="1.0"?>
<sdf version="1.9" xmlns:mrsim="https://mrsim.dev/sdf/1">
  <world name="tiny">
    <mrsim:arena><mrsim:min>-0.6 -0.6</mrsim:min><mrsim:max>0.6 0.6</mrsim:max></mrsim:arena>
)") + models + R"(    <include>
      <uri>)" + MRSIM_SOURCE_DIR + R"(/models/epuck.urdf</uri>
      <name>ugv1</name>
      <pose>-0.1 -0.2 0 0 0 0</pose>
      <mrsim:ugv><mrsim:type>1</mrsim:type></mrsim:ugv>
    </include>
    <mrsim:mission>
      <mrsim:rendezvous name="target"><mrsim:position>0.25 -0.2</mrsim:position></mrsim:rendezvous>
      <mrsim:arrival robot="ugv1" target="target"><mrsim:time>4</mrsim:time><mrsim:heading>0</mrsim:heading></mrsim:arrival>
    </mrsim:mission>
  </world>
</sdf>
)";
}

}  // namespace mrsim::experiments::test
