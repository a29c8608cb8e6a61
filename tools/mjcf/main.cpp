// coop-mjcf: writes the MuJoCo model of the arm(s) from the core's parameters.
//   coop-mjcf [--arm | --bimanual] [--no-payload] [--friction] [-o FILE]
// Default: the bimanual default layout with each arm's share of the plate, to stdout.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "coop/model/bimanual_model.hpp"
#include "coop/model/lwr4.hpp"
#include "coop/hal/sim/mjcf_writer.hpp"

int main(int argc, char** argv) {
  bool bimanual = true, payload = true, friction = false;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--arm") bimanual = false;
    else if (a == "--bimanual") bimanual = true;
    else if (a == "--no-payload") payload = false;
    else if (a == "--friction") friction = true;
    else if (a == "-o" && i + 1 < argc) out = argv[++i];
    else {
      std::fprintf(stderr, "usage: coop-mjcf [--arm | --bimanual] [--no-payload] [--friction] [-o FILE]\n");
      return a == "-h" || a == "--help" ? 0 : 2;
    }
  }
  const coop::BimanualModel model = coop::make_default_bimanual_model();
  std::string xml;
  if (bimanual) {
    xml = coop::mjcf::bimanual_mjcf(model, payload, coop::mjcf::SceneOptions{}, friction);
  } else {
    coop::mjcf::ArmOptions opt;
    opt.include_payload = payload;
    opt.include_friction = friction;
    xml = coop::mjcf::arm_mjcf(model.arm[0], opt);
  }
  if (out.empty()) {
    std::cout << xml;
  } else {
    std::ofstream f(out);
    f << xml;
    if (!f) {
      std::fprintf(stderr, "coop-mjcf: cannot write %s\n", out.c_str());
      return 1;
    }
  }
  return 0;
}
