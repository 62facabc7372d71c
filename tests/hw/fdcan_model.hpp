// Host model of one STM32G474 FDCAN instance and its message RAM, written from RM0440 §44.3-44.4
// (not from the driver: its offsets and bit positions are spelled out here again, so a wrong
// constant in hw/mcu/stm32g474/registers.hpp shows up as a test failure, not as agreement).
//
// Modelled: the INIT/CCE protection of the configuration registers, write-1-to-clear IR, the
// TX FIFO (TXFQS put/get/free level, TXBAR, TXBRP, TXBTO), acceptance filtering of standard
// frames (range, dual, classic-mask, disabled; SFEC FIFO 0/1/reject; ANFS/RRFS), both RX FIFOs
// with blocking mode and message-lost (RF0L), the RXF0A acknowledge, FD frames at a classic
// node (FDOE = 0: protocol error, not stored, REC + 1). Not modelled: bit timing on a wire,
// timestamps, extended filters (LSE must be 0), the TX event FIFO, queue mode, interrupts lines.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

namespace plantar::test::hw {

struct WireFrame {  // a frame as it is on the bus: the DLC code, not a byte count
  std::uint32_t id = 0;
  bool extended = false;
  bool remote = false;
  bool fd = false;
  bool brs = false;
  std::uint8_t dlc = 0;
  std::vector<std::uint8_t> data;  // length per the DLC (classic DLC > 8: 8 bytes)
};

class FdcanModel {
 public:
  static constexpr std::uintptr_t kRegisterBase = 0x40006400u;  // FDCAN1 (RM0440 Table 4)
  static constexpr std::uintptr_t kRamBase = 0x4000A400u;       // SRAMCAN FDCAN1
  static constexpr std::uintptr_t kRamBytes = 0x350u;           // 212 words (§44.3.3)

  FdcanModel();
  bool owns(std::uintptr_t address) const;
  std::uint32_t read(std::uintptr_t address);
  void write(std::uintptr_t address, std::uint32_t value);

  // The bus side: a frame arrives (filtered, stored or lost as the hardware would).
  void deliver(const WireFrame& frame);
  // Transmits every requested TX buffer in request order; returns the frames put on the bus.
  std::vector<WireFrame> transmit();
  std::uint32_t reg(std::uintptr_t offset) const;
  std::uint32_t ram(std::uintptr_t byte_offset) const { return ram_[byte_offset / 4u]; }
  void set_bus_off(bool off);
  static unsigned bytes_for_dlc(std::uint8_t dlc, bool fd);

 private:
  void write_register(std::uintptr_t offset, std::uint32_t value);
  int filter_standard(std::uint32_t id, bool remote, unsigned& filter_index) const;
  void store(unsigned fifo, const WireFrame& f, unsigned filter_index, bool matched);
  void acknowledge(unsigned fifo, std::uint32_t index);

  std::map<std::uintptr_t, std::uint32_t> regs_;
  std::array<std::uint32_t, kRamBytes / 4u> ram_{};
  std::vector<unsigned> tx_order_;  // requested buffers, oldest first
  unsigned tx_put_ = 0;
  unsigned tx_get_ = 0;
  struct RxFifo {
    unsigned put = 0, get = 0, fill = 0;
    bool lost = false;
  };
  RxFifo rx_[2];
};

}  // namespace plantar::test::hw
