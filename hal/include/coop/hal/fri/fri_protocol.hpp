// KUKA LWR-4 Fast Research Interface 1.0 (FRI): the datagrams, field by field, as plain C++ values
// (docs/fri.md; facts from KUKA/DLR friComm.h). These structs are NOT the wire layout: the codec
// (fri_codec.hpp) writes and reads every field explicitly, little-endian, at its documented offset.
// No heap, no OS: usable on the board.
#pragma once

#include <cstddef>
#include <cstdint>

namespace coop::hal::fri {

inline constexpr std::size_t kJoints = 7;         ///< LBR_MNJ
inline constexpr std::size_t kUserSize = 16;      ///< FRI_USER_SIZE
inline constexpr std::size_t kCartFrame = 12;     ///< 3x4 row-major homogeneous frame
inline constexpr std::size_t kCartVec = 6;

inline constexpr std::size_t kMeasurementSize = 916;   ///< bytes on the wire
inline constexpr std::size_t kCommandSize = 376;
inline constexpr std::uint16_t kMeasurementId = 0x2006;
inline constexpr std::uint16_t kCommandId = 0x1005;
inline constexpr std::uint16_t kDefaultRemotePort = 49938;  ///< KRC dlrrc.ini FRISOCK=49938,0

/// Interface state (wire: u16; -1 is 0xFFFF).
enum class FriState : std::int16_t { kInvalid = -1, kOff = 0, kMonitor = 1, kCommand = 2 };
/// Communication quality computed by the KRC over the last 100 packets.
enum class FriQuality : std::int16_t { kInvalid = -1, kUnacceptable = 0, kBad = 1, kOk = 2, kPerfect = 3 };
/// Control strategy reported in RobotState::control.
enum class FriControl : std::uint16_t { kOther = 0, kPosition = 1, kCartImpedance = 2, kJointImpedance = 3 };

/// cmdFlags bits of the command datagram.
namespace cmd_flags {
inline constexpr std::uint32_t kJntPos = 0x0001;
inline constexpr std::uint32_t kJntTrq = 0x0004;
inline constexpr std::uint32_t kJntStiff = 0x0010;
inline constexpr std::uint32_t kJntDamp = 0x0020;
inline constexpr std::uint32_t kCartPos = 0x0100;
inline constexpr std::uint32_t kTcpFt = 0x0400;
inline constexpr std::uint32_t kCartStiff = 0x1000;
inline constexpr std::uint32_t kCartDamp = 0x2000;
inline constexpr std::uint32_t kAll = kJntPos | kJntTrq | kJntStiff | kJntDamp | kCartPos | kTcpFt | kCartStiff |
                                      kCartDamp;
}  // namespace cmd_flags

/// coop's use of the KRL data (boolData bits of the command): the remote asks the KRL program to
/// friStart() (bit set) or friStop() (bit clear). docs/fri.md shows the KRL side.
inline constexpr std::uint16_t kKrlBoolStartRequest = 0x0001;

struct FriHeader {                  // [8]
  std::uint16_t send_seq_count = 0;
  std::uint16_t refl_seq_count = 0;
  std::uint16_t packet_size = 0;
  std::uint16_t datagram_id = 0;
};

struct FriKrlData {                 // [132]
  float real_data[kUserSize] = {};
  std::int32_t int_data[kUserSize] = {};
  std::uint16_t bool_data = 0;
  std::uint16_t fill = 0;
};

struct FriStatistics {              // [20], averaged over the last 100 packets
  float answer_rate = 0;            ///< share of answered packets [0, 1]
  float latency_s = 0;              ///< mean answer latency [s]
  float jitter_s = 0;               ///< latency jitter [s]
  float miss_rate = 0;              ///< share of missed answers [0, 1]
  std::uint32_t miss_counter = 0;   ///< missed answers since friOpen
};

struct FriInterfaceState {          // [40]
  float timestamp_s = 0;
  FriState state = FriState::kOff;
  FriQuality quality = FriQuality::kUnacceptable;
  float desired_msr_sample_time_s = 0;
  float desired_cmd_sample_time_s = 0;
  float safety_limits = 0;
  FriStatistics stat;
};

struct FriRobotState {              // [36]
  std::uint16_t power = 0;          ///< one bit per drive
  std::uint16_t control = 0;        ///< FriControl
  std::uint16_t error = 0;
  std::uint16_t warning = 0;
  float temperature[kJoints] = {};
};

struct FriRobotData {               // [700 = 175 floats]
  float msr_jnt_pos[kJoints] = {};
  float msr_cart_pos[kCartFrame] = {};
  float cmd_jnt_pos[kJoints] = {};
  float cmd_jnt_pos_fri_offset[kJoints] = {};
  float cmd_cart_pos[kCartFrame] = {};
  float cmd_cart_pos_fri_offset[kCartFrame] = {};
  float msr_jnt_trq[kJoints] = {};
  float est_ext_jnt_trq[kJoints] = {};
  float est_ext_tcp_ft[kCartVec] = {};       ///< Fx, Fy, Fz, Tz, Ty, Tx
  float jacobian[kCartVec * kJoints] = {};   ///< row-major 6x7, rows X, Y, Z, RZ, RY, RX
  float mass_matrix[kJoints * kJoints] = {};
  float gravity[kJoints] = {};
};

/// The KRC's datagram of every cycle (916 bytes, id 0x2006).
struct FriMeasurement {
  FriHeader head;
  FriKrlData krl;
  FriInterfaceState intf;
  FriRobotState robot;
  FriRobotData data;
};

struct FriCommandData {             // [236]
  std::uint32_t cmd_flags = 0;
  float jnt_pos[kJoints] = {};
  float cart_pos[kCartFrame] = {};
  float add_jnt_trq[kJoints] = {};
  float add_tcp_ft[kCartVec] = {};
  float jnt_stiffness[kJoints] = {};  ///< [Nm/rad]
  float jnt_damping[kJoints] = {};    ///< normalized
  float cart_stiffness[kCartVec] = {};
  float cart_damping[kCartVec] = {};
};

/// The remote's answer (376 bytes, id 0x1005).
struct FriCommand {
  FriHeader head;
  FriKrlData krl;
  FriCommandData cmd;
};

// ---- byte offsets of the wire layout (hand-computed from the sizes above; the tests check them) ----
namespace offset {
inline constexpr std::size_t kSendSeq = 0, kReflSeq = 2, kPacketSize = 4, kDatagramId = 6;
inline constexpr std::size_t kKrlReal = 8, kKrlInt = 72, kKrlBool = 136, kKrlFill = 138;
// measurement
inline constexpr std::size_t kTimestamp = 140, kState = 144, kQuality = 146, kMsrSampleTime = 148,
                             kCmdSampleTime = 152, kSafetyLimits = 156, kAnswerRate = 160, kLatency = 164,
                             kJitter = 168, kMissRate = 172, kMissCounter = 176;
inline constexpr std::size_t kPower = 180, kControl = 182, kError = 184, kWarning = 186, kTemperature = 188;
inline constexpr std::size_t kMsrJntPos = 216, kMsrCartPos = 244, kCmdJntPos = 292, kCmdJntPosFriOffset = 320,
                             kCmdCartPos = 348, kCmdCartPosFriOffset = 396, kMsrJntTrq = 444,
                             kEstExtJntTrq = 472, kEstExtTcpFt = 500, kJacobian = 524, kMassMatrix = 692,
                             kGravity = 888;
// command
inline constexpr std::size_t kCmdFlags = 140, kJntPos = 144, kCartPos = 172, kAddJntTrq = 220, kAddTcpFt = 248,
                             kJntStiffness = 272, kJntDamping = 300, kCartStiffness = 328, kCartDamping = 352;
}  // namespace offset

static_assert(offset::kGravity + 4 * kJoints == kMeasurementSize, "measurement layout");
static_assert(offset::kCartDamping + 4 * kCartVec == kCommandSize, "command layout");

}  // namespace coop::hal::fri
