#include "agents/dds/translators.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace herding::dds {
namespace {

// Field for field: what goes out is what comes back, bit for bit (doubles travel unchanged).
TEST(Translators, DiagnosticsComeBackFieldForField) {
  core::DiagnosticsMessage in;
  in.agent_id = "d3";
  in.run_id = 0x1234567890abcdefULL;
  in.step = 4711;
  in.psi = 0.1 + 0.2;  // not a round number
  in.psi_prime = -std::nextafter(1.0, 2.0);
  in.psi_prime_rate = std::numeric_limits<double>::denorm_min();
  in.goal = {12.5, -7.0 / 3.0};
  in.mode = "safe-approach";
  msg::Diagnostics wire;
  toWire(in, wire);
  core::DiagnosticsMessage out;
  fromWire(wire, out);
  EXPECT_EQ(out.agent_id, in.agent_id);
  EXPECT_EQ(out.run_id, in.run_id);
  EXPECT_EQ(out.step, in.step);
  EXPECT_EQ(out.psi, in.psi);
  EXPECT_EQ(out.psi_prime, in.psi_prime);
  EXPECT_EQ(out.psi_prime_rate, in.psi_prime_rate);
  EXPECT_EQ(out.goal, in.goal);
  EXPECT_EQ(out.mode, in.mode);
}

TEST(Translators, CommandsComeBackFieldForField) {
  core::CommandMessage in;
  in.agent_id = "attacker";
  in.run_id = 42;
  in.owner = 0xfeedfacecafebeefULL;
  in.step = 99;
  in.velocity = {1.0 / 3.0, -2.0};
  msg::Command wire;
  toWire(in, wire);
  core::CommandMessage out;
  fromWire(wire, out);
  EXPECT_EQ(out.agent_id, in.agent_id);
  EXPECT_EQ(out.run_id, in.run_id);
  EXPECT_EQ(out.owner, in.owner);
  EXPECT_EQ(out.step, in.step);
  EXPECT_EQ(out.velocity, in.velocity);
}

}  // namespace
}  // namespace herding::dds
