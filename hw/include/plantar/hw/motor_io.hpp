// The motor driver's view of its board: the raw measurements one PWM period delivers and the
// command it answers with, plus the peripheral interfaces a port implements. Counts, not SI:
// the conversion is the firmware's, so recorded samples replay through exactly the MCU code.
#pragma once

#include <cstddef>
#include <cstdint>

namespace plantar::hw {

struct MotorSensorSample {
  std::uint16_t current_counts[3];  // phases a, b, c; sampled at the PWM centre
  std::uint16_t bus_voltage_counts;
  std::uint16_t temperature_counts;
  std::uint32_t motor_encoder_counts;   // single-turn absolute, motor shaft
  std::uint32_t output_encoder_counts;  // single-turn absolute, output shaft
  bool motor_encoder_valid;
  bool output_encoder_valid;
};

struct PwmCommand {
  float duty[3];        // high-side on-time fractions, 0..1
  bool bridge_enabled;  // false: all six switches open (coast)
};

// Centre-aligned three-phase PWM timer. Its update interrupt (once per period, at the centre,
// where the ADC samples) calls the handler registered with set_update_handler.
class PwmTimer {
 public:
  using UpdateHandler = void (*)(void* context);
  virtual ~PwmTimer() = default;
  virtual void set_update_handler(UpdateHandler handler, void* context) = 0;
  virtual void apply(const PwmCommand& command) = 0;
  virtual std::uint32_t frequency_Hz() const = 0;
};

// Phase currents, bus voltage and temperature, converted synchronously with the PWM centre.
class MotorAdc {
 public:
  virtual ~MotorAdc() = default;
  virtual void read(MotorSensorSample& sample) = 0;  // fills the ADC fields
};

class AbsoluteEncoder {
 public:
  virtual ~AbsoluteEncoder() = default;
  // Returns false when the encoder reports an error (CRC, magnet lost, no answer).
  virtual bool read(std::uint32_t& counts) = 0;
  virtual std::uint32_t bits() const = 0;
};

class Watchdog {
 public:
  virtual ~Watchdog() = default;
  virtual void kick() = 0;
};

// Non-volatile storage for parameters (a flash sector on the MCU).
class ParameterStorage {
 public:
  virtual ~ParameterStorage() = default;
  virtual std::size_t size() const = 0;
  virtual bool read(std::size_t offset, std::uint8_t* data, std::size_t length) = 0;
  virtual bool erase() = 0;
  virtual bool write(std::size_t offset, const std::uint8_t* data, std::size_t length) = 0;
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_us() const = 0;
};

}  // namespace plantar::hw
