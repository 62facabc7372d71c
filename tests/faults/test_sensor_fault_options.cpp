// The sensor-fault options of the simulated boards (sim/nodes simnode/sensor_faults.hpp; issue 12):
// what they schedule, and bad values refused - by the parser with a message, by the programs
// with exit code 2 before they open a bus.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "plantar/simnode/sensor_faults.hpp"

namespace {

namespace sn = plantar::simnode;
using plantar::sim::ImuFault;

TEST(SensorFaultOptions, EncoderWindowsAreHalfOpenOrForever) {
  sn::MotorSensorFaults f;
  EXPECT_TRUE(f.parse("--fault-encoder-at", "9:4"));
  EXPECT_TRUE(f.parse("--fault-encoder-at", "20"));
  EXPECT_FALSE(f.parse("--fault-loss", "0.1"));  // not a sensor fault: left to the caller
  EXPECT_FALSE(f.encoder_disconnected(8.999));
  EXPECT_TRUE(f.encoder_disconnected(9.0));
  EXPECT_TRUE(f.encoder_disconnected(12.999));
  EXPECT_FALSE(f.encoder_disconnected(13.0));
  EXPECT_FALSE(f.encoder_disconnected(19.9));
  EXPECT_TRUE(f.encoder_disconnected(1e5));  // "20": for ever
}

TEST(SensorFaultOptions, VoltageProfileIsPiecewiseConstantNominalBeforeItsFirstStep) {
  sn::MotorSensorFaults f;
  ASSERT_TRUE(f.parse("--fault-vbus", "15:40,18:30,19.5:48"));
  EXPECT_FALSE(sn::voltage_at(f.bus_voltage, 14.9).has_value());
  EXPECT_EQ(*sn::voltage_at(f.bus_voltage, 15.0), 40.0);
  EXPECT_EQ(*sn::voltage_at(f.bus_voltage, 17.99), 40.0);
  EXPECT_EQ(*sn::voltage_at(f.bus_voltage, 18.0), 30.0);
  EXPECT_EQ(*sn::voltage_at(f.bus_voltage, 1000.0), 48.0);
  EXPECT_THROW(f.parse("--fault-vbus", "1:40"), std::invalid_argument) << "given twice";
}

TEST(SensorFaultOptions, BadMotorValuesAreRefusedWithTheOption) {
  for (const auto& [option, value] : {std::pair{"--fault-encoder-at", "x"},
                                      {"--fault-encoder-at", "-1"},
                                      {"--fault-encoder-at", "3:0"},
                                      {"--fault-encoder-at", "3:"},
                                      {"--fault-encoder-at", ""},
                                      {"--fault-vbus", "1"},
                                      {"--fault-vbus", "1:40,1:30"},
                                      {"--fault-vbus", "2:30,1:40"},
                                      {"--fault-vbus", "1:101"},
                                      {"--fault-vbus", "1:-5"},
                                      {"--fault-vbus", "1:nan"},
                                      {"--fault-vbus", "1:40,"},
                                      {"--fault-vbus", ""}}) {
    sn::MotorSensorFaults f;
    try {
      f.parse(option, value);
      ADD_FAILURE() << option << " " << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
    }
    EXPECT_FALSE(f.any()) << "state unchanged";
  }
}

TEST(SensorFaultOptions, ImuFaultsNameBoardImuModeAndWindow) {
  const auto specs = sn::parse_imu_faults(
      "--fault-imu", "33:11:absent@9:3,33:4:stuck@9,34:0:saturated@1:2,33:4:wrong-chip@20:1");
  ASSERT_EQ(specs.size(), 4u);
  EXPECT_EQ(specs[0].board, 33);
  EXPECT_EQ(specs[0].imu, 11);
  EXPECT_EQ(specs[0].mode, ImuFault::kAbsent);
  EXPECT_EQ(*sn::imu_fault_at(specs, 33, 11, 9.0), ImuFault::kAbsent);
  EXPECT_EQ(*sn::imu_fault_at(specs, 33, 11, 12.0), ImuFault::kNone);  // back
  EXPECT_FALSE(sn::imu_fault_at(specs, 33, 10, 9.5).has_value());      // never named: left alone
  EXPECT_FALSE(sn::imu_fault_at(specs, 34, 11, 9.5).has_value());      // another board's
  EXPECT_EQ(*sn::imu_fault_at(specs, 33, 4, 8.0), ImuFault::kNone);
  EXPECT_EQ(*sn::imu_fault_at(specs, 33, 4, 100.0), ImuFault::kStuck);       // for ever ...
  EXPECT_EQ(*sn::imu_fault_at(specs, 33, 4, 20.5), ImuFault::kWrongWhoAmI);  // ... the last wins
  EXPECT_EQ(*sn::imu_fault_at(specs, 34, 0, 1.5), ImuFault::kSaturated);
}

TEST(SensorFaultOptions, BadImuValuesAreRefused) {
  for (const char* bad :
       {"", "33:11:absent", "33:11@9", "35:1:stuck@1", "32:1:stuck@1", "33:13:stuck@1",
        "33:-1:stuck@1", "33.0:1:stuck@1", "33:1.5:stuck@1", "33:1:gone@1", "33:1:stuck@-1",
        "33:1:stuck@1:0", "33:1:stuck@1,", "33:1:2:stuck@1"}) {
    EXPECT_THROW(sn::parse_imu_faults("--fault-imu", bad), std::invalid_argument) << bad;
  }
}

// The programs exit 2 on a bad value before they open a bus (the bus named does not exist: a
// program that got that far would exit 1).
int exit_code(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SensorFaultOptions, ProgramsExit2BeforeOpeningABus) {
  const std::string motor = std::string(PLANTAR_SIM_MOTOR) +
                            " --bus plantar_no_such_bus --node 1 --flash-dir " +
                            PLANTAR_FAULT_OPTIONS_DIR;
  const std::string imu = std::string(PLANTAR_SIM_IMU) + " --bus plantar_no_such_bus --node 33";
  EXPECT_EQ(exit_code(motor + " --fault-encoder-at 3:0"), 2);
  EXPECT_EQ(exit_code(motor + " --fault-vbus 5:40,4:30"), 2);
  EXPECT_EQ(exit_code(imu + " --fault-imu 33:13:absent@1"), 2);
  EXPECT_EQ(exit_code(imu + " --fault-imu 34:1:absent@1"), 2) << "board 34 is not run";
  EXPECT_EQ(exit_code(motor + " --fault-encoder-at 3:1 --fault-vbus 1:40"), 1) << "bus missing";
}

}  // namespace
