// coop-run's configuration (tools/coop-run/run_config.hpp): the example files in docs/ parse, and every kind of
// mistake is refused with a message that names the key and what it accepts, leaving the configuration as it was.
#include <CppUTest/TestHarness.h>

#include <string>

#include "drive_description.hpp"
#include "run_config.hpp"

using coop::tools::run::config_from_json;
using coop::tools::run::load_drive_description;
using coop::tools::run::load_config;
using coop::tools::run::RunConfig;
using nlohmann::json;

namespace {

json fri_config() {
  return json::parse(R"({"transport": "fri",
    "fri": {"arms": [{"krc_address": "10.0.0.10"}, {"local_port": 49939, "krc_address": "10.0.0.11"}]}})");
}

/// The message for `j`, which must be refused, with `config` unchanged.
std::string refused(const json& j) {
  RunConfig config;
  config.log_dir = "untouched";
  std::string error;
  CHECK_FALSE(config_from_json(j, config, error));
  STRCMP_EQUAL("untouched", config.log_dir.c_str());
  CHECK(!error.empty());
  return error;
}

bool mentions(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_GROUP(RunConfig){};

TEST(RunConfig, TheExampleFilesInDocsParse) {
  for (const char* name : {"coop-run-fri.json", "coop-run-can.json", "coop-run-ethercat.json"}) {
    RunConfig c;
    std::string error;
    const bool good = load_config(std::string(COOP_DOCS_DIR) + "/" + name, c, error);
    if (!good) FAIL(error.c_str());
  }
  RunConfig c;
  std::string error;
  CHECK(load_config(std::string(COOP_DOCS_DIR) + "/coop-run-fri.json", c, error));
  STRCMP_EQUAL("fri", c.transport.c_str());
  STRCMP_EQUAL("192.168.0.11", c.fri.arms[1].krc_address.c_str());
  CHECK_EQUAL(49939, c.fri.arms[1].local_port);
  CHECK_EQUAL(1, c.real_time.cpu);
  CHECK(c.save_skill_after_repetition);
  CHECK(c.controller.control.mode == coop::StiffnessMode::kForce);
  CHECK(load_config(std::string(COOP_DOCS_DIR) + "/coop-run-can.json", c, error));
  CHECK(c.has_grasp);
  DOUBLES_EQUAL(1.2, c.grasp.mass_kg, 0.0);
  STRCMP_EQUAL("can1", c.can.interfaces[1].c_str());
  // its drive description, relative to the file's folder, loads and maps coop's standard CAN FD layout
  coop::hal::can::DriveDescription description;
  coop::hal::can::DescriptionSummary summary;
  if (!load_drive_description(c.can.drive_description, c.can.fd, description, summary, error)) FAIL(error.c_str());
  CHECK_EQUAL(100, summary.heartbeat_ms);
  CHECK(summary.mode_cst);
  CHECK_EQUAL(1000u, summary.cycle_us);
  CHECK(load_config(std::string(COOP_DOCS_DIR) + "/coop-run-ethercat.json", c, error));
  STRCMP_EQUAL("udp", c.ethercat.carrier.c_str());
  CHECK_EQUAL(34980, c.ethercat.peer_port);
}

TEST(RunConfig, DefaultsFillWhatTheFileLeavesOut) {
  RunConfig c;
  std::string error;
  CHECK(config_from_json(fri_config(), c, error));
  STRCMP_EQUAL("0.0.0.0", c.fri.arms[0].local_address.c_str());
  CHECK_EQUAL(49938, c.fri.arms[0].local_port);
  DOUBLES_EQUAL(0.001, c.fri.cycle_time_s, 0.0);
  CHECK_EQUAL(80, c.real_time.priority);
  CHECK_FALSE(c.real_time.allow_non_rt);
  DOUBLES_EQUAL(1.0, c.controller.control.damping_ratio, 0.0);
  CHECK(c.skill_file.empty());
}

TEST(RunConfig, UnknownKeysAreRefusedAtEveryLevelByTheirPath) {
  json j = fri_config();
  j["colour"] = "red";
  CHECK(mentions(refused(j), "'colour' is not a key here"));
  j = fri_config();
  j["fri"]["arms"][1]["krc_prot"] = 49938;
  const std::string e = refused(j);
  CHECK(mentions(e, "'fri.arms[1].krc_prot'"));
  CHECK(mentions(e, "krc_port"));  // the allowed keys are listed
  j = fri_config();
  j["controller"] = {{"dampingratio", 1.0}};
  CHECK(mentions(refused(j), "'controller.dampingratio'"));
}

TEST(RunConfig, WrongTypesAndValuesOutOfRangeNameTheKeyAndTheRange) {
  json j = fri_config();
  j["fri"]["arms"][0]["krc_port"] = 70000;
  std::string e = refused(j);
  CHECK(mentions(e, "'fri.arms[0].krc_port'"));
  CHECK(mentions(e, "70000 is not in [0, 65535]"));
  j = fri_config();
  j["fri"]["arms"][0]["krc_port"] = "49938";
  CHECK(mentions(refused(j), "must be an integer in [0, 65535]"));
  j = fri_config();
  j["fri"]["arms"][0]["krc_port"] = 49938.5;
  CHECK(mentions(refused(j), "must be an integer"));
  j = fri_config();
  j["real_time"] = {{"priority", -1}};
  CHECK(mentions(refused(j), "'real_time.priority' -1 is not in [1, 99]"));
  j = fri_config();
  j["controller"] = {{"damping_ratio", 0}};
  CHECK(mentions(refused(j), "'controller.damping_ratio' 0 is not in (0, 4]"));
  j = fri_config();
  j["controller"] = {{"max_absolute_force_N", -60}};
  CHECK(mentions(refused(j), "'controller.max_absolute_force_N'"));
  j = fri_config();
  j["controller"] = {{"stiffness_mode", "forces"}};
  CHECK(mentions(refused(j), "\"forces\" is not one of \"force\", \"acceleration\""));
  j = fri_config();
  j["fri"]["arms"][1]["krc_address"] = "10.0.0.300";
  CHECK(mentions(refused(j), "is not an IPv4 address"));
  j = fri_config();
  j["save_skill_after_repetition"] = "yes";
  CHECK(mentions(refused(j), "must be true or false"));
  CHECK(mentions(refused(json::array()), "must be a JSON object"));
}

TEST(RunConfig, TheTransportsSectionIsRequiredAndTheOthersRefused) {
  CHECK(mentions(refused(json::object()), "'transport' is required"));
  json j = fri_config();
  j["transport"] = "profinet";
  CHECK(mentions(refused(j), "\"profinet\" is not one of"));
  j = fri_config();
  j.erase("fri");
  CHECK(mentions(refused(j), "'fri' is required with transport \"fri\""));
  j = fri_config();
  j["can"] = {{"interfaces", {"can0", "can1"}}};
  CHECK(mentions(refused(j), "'can' is not used with transport \"fri\""));
  // every KRC's address is required: no "answer whoever sent the last datagram"
  j = fri_config();
  j["fri"]["arms"][0].erase("krc_address");
  CHECK(mentions(refused(j), "'fri.arms[0].krc_address' is required"));
  j = fri_config();
  j["fri"]["arms"][1]["local_port"] = 49938;
  CHECK(mentions(refused(j), "must differ from arm 1's"));
  j = json::parse(R"({"transport": "cia402-can", "can": {"interfaces": ["can0", "can0"]}})");
  CHECK(mentions(refused(j), "two different interfaces"));
  // the EtherCAT-style link is no EtherCAT master: real Ethernet is refused with the reason
  j = json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "raw", "interface": "eth1", "peer_mac": "02:00:00:00:00:01"}})");
  CHECK(mentions(refused(j), "'ethercat.carrier' \"raw\" is refused"));
  CHECK(mentions(refused(j), "SOEM or IgH"));
  j = json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"interface": "eth1"}})");
  CHECK(mentions(refused(j), "'ethercat.interface' is not used with carrier \"udp\""));
  // the EtherCAT-style link's carriers: each with its own keys
  j = json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "udp", "interface": "eth1"}})");
  CHECK(mentions(refused(j), "'ethercat.interface' is not used with carrier \"udp\""));
  j = json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "udp", "local_port": 5000, "peer_port": 5000}})");
  CHECK(mentions(refused(j), "must differ from 'ethercat.local_port'"));
  j = json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "pigeon"}})");
  CHECK(mentions(refused(j), "is not one of \"raw\", \"udp\""));
  j = fri_config();
  j["save_skill_after_repetition"] = true;  // the skill file may come from the command line (coop-run checks it)
  RunConfig c;
  std::string error;
  CHECK(config_from_json(j, c, error));
}

TEST(RunConfig, TheEthercatUdpCarrierTakesItsPortsAndDefaults) {
  RunConfig c;
  std::string error;
  CHECK(config_from_json(json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "udp"}})"), c, error));
  CHECK_EQUAL(std::string("udp"), c.ethercat.carrier);
  CHECK_EQUAL(34981, c.ethercat.local_port);
  CHECK_EQUAL(34980, c.ethercat.peer_port);
  CHECK(config_from_json(
      json::parse(R"({"transport": "cia402-ethercat", "ethercat": {"carrier": "udp", "local_port": 40001, "peer_port": 40000}})"),
      c, error));
  CHECK_EQUAL(40001, c.ethercat.local_port);
  CHECK_EQUAL(40000, c.ethercat.peer_port);
}

TEST(RunConfig, AFileThatIsNotJsonOrMissingIsRefused) {
  RunConfig c;
  std::string error;
  CHECK_FALSE(load_config("/nonexistent/coop-run.json", c, error));
  CHECK(mentions(error, "cannot read"));
  CHECK_FALSE(load_config(std::string(COOP_DOCS_DIR) + "/controller.md", c, error));
  CHECK(mentions(error, "is not valid JSON"));
}

TEST(RunConfig, TheLeadBoundTheSettledGoalAndTheFrictionCompensationAreTakenAndChecked) {
  json j = fri_config();
  j["controller"] = {{"goal_from_settled_pose", false}, {"free_lead_m", 0.015}, {"stop_lead_m", 0.03},
                     {"friction_compensation", 0.5}};
  RunConfig config;
  std::string error;
  CHECK(config_from_json(j, config, error));
  CHECK_FALSE(config.controller.goal_from_settled_pose);
  DOUBLES_EQUAL(0.015, config.controller.lead_bound.free_lead_m, 0);
  DOUBLES_EQUAL(0.03, config.controller.lead_bound.stop_lead_m, 0);
  DOUBLES_EQUAL(0.5, config.controller.control.friction_compensation, 0);
  RunConfig defaults;
  CHECK(config_from_json(fri_config(), defaults, error));
  CHECK(defaults.controller.goal_from_settled_pose);           // the reading of Algorithm 1 by default
  DOUBLES_EQUAL(0.0, defaults.controller.lead_bound.free_lead_m, 0);  // the paper's (38) by default
  DOUBLES_EQUAL(0.0, defaults.controller.control.friction_compensation, 0);
  CHECK(defaults.controller.lead_bound.gate == coop::LeadBoundGate::kPersonForce);
  CHECK(defaults.controller.external_torques_include_object);
  j["controller"] = {{"free_lead_m", 0.015}, {"lead_bound_gate", "always"}, {"external_torques_include_object", false}};
  CHECK(config_from_json(j, config, error));
  CHECK(config.controller.lead_bound.gate == coop::LeadBoundGate::kAlways);
  CHECK_FALSE(config.controller.external_torques_include_object);
  j["controller"] = {{"lead_bound_gate", "sometimes"}};
  CHECK(mentions(refused(j), "lead_bound_gate"));
  j["controller"] = {{"free_lead_m", 0.04}, {"stop_lead_m", 0.03}};  // the gate must close after it opens
  CHECK(mentions(refused(j), "'controller' is refused by the controller's validation"));
  j["controller"] = {{"friction_compensation", 1.5}};
  CHECK(mentions(refused(j), "'controller.friction_compensation' 1.5 is not in [0, 1]"));
}

TEST(RunConfig, TheSpreadFromTheImpedanceForceAndItsGainsKeepTheInitialStiffness) {
  json j = fri_config();
  j["controller"] = {{"spread_from_impedance_force", true}, {"k_ao", 0.04}, {"eps", 2e-5}};
  RunConfig config;
  std::string error;
  CHECK(config_from_json(j, config, error));
  CHECK(config.controller.spread_from_impedance_force);
  DOUBLES_EQUAL(0.04, config.controller.stiffness.k_ao, 0);
  DOUBLES_EQUAL(2e-5, config.controller.stiffness.eps, 0);
  const auto& s = config.controller.stiffness;
  DOUBLES_EQUAL(100.0, s.k_ao / (s.s0 + s.eps), 1e-9);  // the paper's initial 100 N/m across the path
  DOUBLES_EQUAL(3.8e-4, s.s0, 1e-15);
  RunConfig defaults;
  CHECK(config_from_json(fri_config(), defaults, error));
  CHECK_FALSE(defaults.controller.spread_from_impedance_force);  // the paper's (31) by default
  DOUBLES_EQUAL(1.9e-4, defaults.controller.stiffness.s0, 1e-15);
  // an eps so large that no positive s_0 gives 100 N/m
  j["controller"] = {{"k_ao", 0.02}, {"eps", 5e-4}};
  CHECK(mentions(refused(j), "'controller.k_ao' over 'controller.eps' must give more than the initial 100 N/m"));
}
