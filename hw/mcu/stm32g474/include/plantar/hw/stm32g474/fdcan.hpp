// FDCAN driver for the STM32G474 (RM0440 §44): one instance, polled, behind hw::CanController.
//
// The message RAM has a fixed layout on the G4 (registers.hpp, msgram): 28 standard filters,
// two 3-element RX FIFOs, 3 TX buffers used as a FIFO. The driver uses RX FIFO 0 only: the
// hardware filters accept exactly the ids given at init (dual-id filter elements, two ids each)
// and reject everything else, remote and extended frames included, so the CPU never sees another
// node's traffic (ranges take one element each, ids one per pair). At the 1 kHz command rate one
// FIFO of three is enough when it is drained every period (the joint interrupt does); a frame lost
// to a full FIFO is counted (RF0L), never silent.
//
// The same source runs on the board and against the host model of tests/hw (mmio.hpp).
#pragma once

#include <cstdint>

#include "plantar/hw/can_controller.hpp"
#include "plantar/hw/stm32g474/registers.hpp"

namespace plantar::hw::stm32g474 {

// One bit phase in time quanta: 1 (sync) + seg1 (prop + phase 1) + seg2 per bit.
struct FdcanPhaseTiming {
  std::uint32_t prescaler, seg1, seg2, sjw;
  std::uint32_t quanta() const { return 1u + seg1 + seg2; }
};

enum class FdcanInitResult : std::uint8_t {
  kOk = 0,
  kNoNominalTiming = 1,  // no prescaler/segments give this nominal rate from the kernel clock
  kNoDataTiming = 2,     // ... nor this data rate
  kTooManyIds = 3,       // ids and ranges need more than the 28 standard filter elements
  kNoInitAck = 4,        // CCCR.INIT never read back as 1
  kNoNormalAck = 5,      // CCCR.INIT never read back as 0
};

struct FdcanIdRange {  // first..last inclusive (a range filter element, SFT = 00)
  std::uint16_t first, last;
};

struct FdcanSettings {
  std::uint32_t kernel_clock_hz = 170000000u;  // PCLK1 (RCC CCIPR.FDCANSEL = 10), CKDIV /1
  std::uint32_t nominal_bit_rate = 1000000u;
  std::uint32_t data_bit_rate = 5000000u;
  bool fd = true;                      // CCCR.FDOE: FD frames; false = classic-only node
  bool bit_rate_switch = true;         // CCCR.BRSE (FD only)
  const std::uint16_t* ids = nullptr;  // standard ids to accept (all others rejected)
  unsigned id_count = 0;
  const FdcanIdRange* ranges = nullptr;  // and id ranges (e.g. all group command ids)
  unsigned range_count = 0;
};

struct FdcanCounters {
  std::uint32_t sent = 0;
  std::uint32_t tx_refused = 0;  // TX FIFO full, bus off or a frame this setup cannot send
  std::uint32_t received = 0;
  std::uint32_t rx_overruns = 0;      // RF0L episodes: each lost at least one frame
  std::uint32_t rx_bad_frames = 0;    // dropped: classic DLC > 8, extended/remote, FD at classic
  std::uint32_t protocol_errors = 0;  // PEA/PED episodes (e.g. an FD frame at a classic node)
};

class Fdcan final : public CanController, public StaticStorageOnly {
 public:
  explicit Fdcan(std::uintptr_t registers = base::kFdcan1, std::uintptr_t ram = base::kSramCan)
      : regs_(registers), ram_(ram) {}

  // Configures the instance (RM0440 §44.3.2 "software initialisation") and leaves INIT mode.
  FdcanInitResult init(const FdcanSettings& settings, std::uint32_t polls = 200000u);

  bool send(const CanFrame& frame) override;
  bool receive(CanFrame& frame) override;
  CanErrorState error_state() const override;
  bool supports_fd() const override { return fd_; }

  const FdcanCounters& counters() const { return counters_; }

  // Bit timings with the sample point nearest `sample_point_permille`, the fewest prescaler
  // steps (most quanta) first; false when no setting of the register fields fits (§44.4.3/8).
  static bool nominal_timing(std::uint32_t clock_hz, std::uint32_t rate, FdcanPhaseTiming& t,
                             std::uint32_t sample_point_permille = 800u);
  static bool data_timing(std::uint32_t clock_hz, std::uint32_t rate, FdcanPhaseTiming& t,
                          std::uint32_t sample_point_permille = 750u);
  static std::uint32_t nbtp_value(const FdcanPhaseTiming& t);
  static std::uint32_t dbtp_value(const FdcanPhaseTiming& t, bool delay_compensation);

 private:
  Reg r(std::uintptr_t offset) const { return Reg(regs_ + offset); }
  Reg ram_word(std::uintptr_t offset) const { return Reg(ram_ + offset); }
  void count_status_flags();
  bool frame_sendable(const CanFrame& frame) const;

  std::uintptr_t regs_;
  std::uintptr_t ram_;
  bool fd_ = false;
  bool brs_ = false;
  mutable FdcanCounters counters_{};
};

}  // namespace plantar::hw::stm32g474
