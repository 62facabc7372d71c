#include "fdcan_model.hpp"

#include <stdexcept>

namespace plantar::test::hw {
namespace {
// Register offsets (RM0440 §44.4, Table 402)
constexpr std::uintptr_t kCccr = 0x18, kNbtp = 0x1C, kDbtp = 0x0C, kTdcr = 0x48, kEcr = 0x40,
                         kPsr = 0x44, kIr = 0x50, kRxgfc = 0x80, kRxf0s = 0x90, kRxf0a = 0x94,
                         kRxf1s = 0x98, kRxf1a = 0x9C, kTxbc = 0xC0, kTxfqs = 0xC4, kTxbrp = 0xC8,
                         kTxbar = 0xCC, kTxbto = 0xD4;
constexpr std::uint32_t kInit = 1u << 0, kCce = 1u << 1, kFdoe = 1u << 8;
// Message RAM (§44.3.3): element starts in bytes
constexpr std::uintptr_t kRxFifoStart[2] = {0x0B0, 0x188};
constexpr std::uintptr_t kTxStart = 0x278, kElement = 72;
constexpr unsigned kDepth = 3;
// IR bits: RF0N 0, RF0F 1, RF0L 2, RF1N 3, RF1F 4, RF1L 5, PEA 21
constexpr std::uint32_t kIrNew[2] = {1u << 0, 1u << 3}, kIrFull[2] = {1u << 1, 1u << 4},
                        kIrLost[2] = {1u << 2, 1u << 5}, kIrPea = 1u << 21;

bool protected_register(std::uintptr_t off) {
  return off == kNbtp || off == kDbtp || off == kTdcr || off == kRxgfc || off == kTxbc ||
         off == 0x84 /*XIDAM*/ || off == 0x10 /*TEST*/;
}
}  // namespace

FdcanModel::FdcanModel() {
  // Reset values (§44.4): CCCR INIT = 1; NBTP 0x06000A03; DBTP 0x00000A33; PSR 0x00000707;
  // TXFQS: 3 free buffers.
  regs_[kCccr] = kInit;
  regs_[kNbtp] = 0x06000A03u;
  regs_[kDbtp] = 0x00000A33u;
  regs_[kPsr] = 0x00000707u;
  regs_[kTxfqs] = 3u;
}

unsigned FdcanModel::bytes_for_dlc(std::uint8_t dlc, bool fd) {
  static constexpr unsigned kFd[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  if (!fd) return dlc > 8u ? 8u : dlc;
  return kFd[dlc & 0xFu];
}

bool FdcanModel::owns(std::uintptr_t a) const {
  return (a >= kRegisterBase && a < kRegisterBase + 0x400u) ||
         (a >= kRamBase && a < kRamBase + kRamBytes);
}

std::uint32_t FdcanModel::reg(std::uintptr_t offset) const {
  const auto it = regs_.find(offset);
  return it == regs_.end() ? 0u : it->second;
}

std::uint32_t FdcanModel::read(std::uintptr_t a) {
  if (a >= kRamBase) return ram_[(a - kRamBase) / 4u];
  const std::uintptr_t off = a - kRegisterBase;
  if (off == kRxf0s || off == kRxf1s) {
    const RxFifo& q = rx_[off == kRxf0s ? 0 : 1];
    return q.fill | (q.get << 8) | (q.put << 16) | (q.fill == kDepth ? 1u << 24 : 0u) |
           (q.lost ? 1u << 25 : 0u);
  }
  if (off == kTxfqs) {
    const auto pending = static_cast<unsigned>(tx_order_.size());
    const unsigned free_level = kDepth - pending;
    return free_level | (tx_get_ << 8) | (tx_put_ << 16) | (free_level == 0 ? 1u << 21 : 0u);
  }
  return reg(off);
}

void FdcanModel::write(std::uintptr_t a, std::uint32_t v) {
  if (a >= kRamBase) {
    ram_[(a - kRamBase) / 4u] = v;
    return;
  }
  write_register(a - kRegisterBase, v);
}

void FdcanModel::write_register(std::uintptr_t off, std::uint32_t v) {
  const std::uint32_t cccr = reg(kCccr);
  const bool configurable = (cccr & kInit) != 0u && (cccr & kCce) != 0u;
  if (protected_register(off)) {
    if (configurable) regs_[off] = v;  // otherwise the write is ignored (§44.4.7, CCE)
    return;
  }
  switch (off) {
    case kCccr: {
      std::uint32_t next = v;
      if ((v & kInit) == 0u) next &= ~kCce;     // CCE clears with INIT
      if ((cccr & kInit) == 0u) next &= ~kCce;  // CCE only settable while INIT = 1
      if (!configurable) next = (next & (kInit | kCce)) | (cccr & ~(kInit | kCce));
      regs_[kCccr] = next;
      return;
    }
    case kIr:
      regs_[kIr] = reg(kIr) & ~v;  // write 1 to clear
      if ((v & kIrLost[0]) != 0u) rx_[0].lost = false;
      if ((v & kIrLost[1]) != 0u) rx_[1].lost = false;
      return;
    case kRxf0a:
      acknowledge(0, v & 0x7u);
      return;
    case kRxf1a:
      acknowledge(1, v & 0x7u);
      return;
    case kTxbar:
      for (unsigned b = 0; b < kDepth; ++b) {
        if ((v & (1u << b)) == 0u) continue;
        if (b != tx_put_ || tx_order_.size() == kDepth) {
          throw std::logic_error("TXBAR names a buffer that is not the FIFO's put index");
        }
        tx_order_.push_back(b);
        regs_[kTxbrp] = reg(kTxbrp) | (1u << b);
        tx_put_ = (tx_put_ + 1u) % kDepth;
      }
      return;
    case kEcr:
    case kPsr:
    case kRxf0s:
    case kRxf1s:
    case kTxfqs:
    case kTxbrp:
    case kTxbto:
      return;  // read-only
    default:
      regs_[off] = v;
  }
}

void FdcanModel::acknowledge(unsigned fifo, std::uint32_t index) {
  RxFifo& q = rx_[fifo];
  if (q.fill == 0u || index >= kDepth) return;
  // Acknowledging index k frees every element from the get index up to k (§44.4.24).
  const unsigned freed = (index + kDepth - q.get) % kDepth + 1u;
  if (freed > q.fill) return;
  q.fill -= freed;
  q.get = (index + 1u) % kDepth;
}

void FdcanModel::set_bus_off(bool off) {
  regs_[kPsr] = off ? (reg(kPsr) | (1u << 7)) : (reg(kPsr) & ~(1u << 7));
}

int FdcanModel::filter_standard(std::uint32_t id, bool remote, unsigned& filter_index) const {
  const std::uint32_t rxgfc = reg(kRxgfc);
  if (remote && (rxgfc & 0x2u) != 0u) return -1;  // RRFS
  const unsigned lss = (rxgfc >> 16) & 0x1Fu;
  for (unsigned i = 0; i < lss && i < 28u; ++i) {
    const std::uint32_t e = ram_[i];
    const std::uint32_t sft = e >> 30, sfec = (e >> 27) & 7u;
    const std::uint32_t id1 = (e >> 16) & 0x7FFu, id2 = e & 0x7FFu;
    bool match = false;
    switch (sft) {
      case 0:
        match = id >= id1 && id <= id2;
        break;
      case 1:
        match = id == id1 || id == id2;
        break;
      case 2:
        match = (id & id2) == (id1 & id2);
        break;
      default:
        break;  // disabled
    }
    if (!match || sfec == 0u) continue;
    filter_index = i;
    if (sfec == 3u) return -1;
    if (sfec == 1u || sfec == 5u) return 0;
    if (sfec == 2u || sfec == 6u) return 1;
    return -1;  // priority-only (100) is not used by the driver: treat as not stored
  }
  const std::uint32_t anfs = (rxgfc >> 4) & 3u;
  return anfs == 0u ? 2 : (anfs == 1u ? 3 : -1);  // 2/3: FIFO 0/1, no filter matched
}

void FdcanModel::deliver(const WireFrame& f) {
  const std::uint32_t cccr = reg(kCccr);
  if ((cccr & kInit) != 0u) return;  // not on the bus
  if (f.fd && (cccr & kFdoe) == 0u) {
    // A classic node sees an FD frame's FDF bit as a form error (§44.3.1, ISO 11898-1).
    regs_[kIr] = reg(kIr) | kIrPea;
    regs_[kPsr] = (reg(kPsr) & ~7u) | 2u;  // LEC = form error
    const std::uint32_t rec = ((reg(kEcr) >> 8) & 0x7Fu) + 1u;
    regs_[kEcr] = (reg(kEcr) & ~(0x7Fu << 8)) | ((rec & 0x7Fu) << 8);
    return;
  }
  if (f.extended) {
    if (((reg(kRxgfc) >> 2) & 3u) >= 2u) return;  // ANFE reject (extended filters not modelled)
    store(((reg(kRxgfc) >> 2) & 3u), f, 0, false);
    return;
  }
  unsigned index = 0;
  const int where = filter_standard(f.id, f.remote, index);
  if (where < 0) return;
  store(static_cast<unsigned>(where % 2), f, index, where < 2);
}

void FdcanModel::store(unsigned fifo, const WireFrame& f, unsigned filter_index, bool matched) {
  RxFifo& q = rx_[fifo];
  if (q.fill == kDepth) {
    // Blocking mode (RXGFC.FnOM = 0): the new frame is lost (§44.3.7).
    q.lost = true;
    regs_[kIr] = reg(kIr) | kIrLost[fifo];
    return;
  }
  const std::uintptr_t e = (kRxFifoStart[fifo] + q.put * kElement) / 4u;
  ram_[e] = (f.extended ? (f.id & 0x1FFFFFFFu) | (1u << 30) : (f.id & 0x7FFu) << 18) |
            (f.remote ? 1u << 29 : 0u);
  ram_[e + 1] = (matched ? 0u : 1u << 31) | ((filter_index & 0x7Fu) << 24) |
                (f.fd ? 1u << 21 : 0u) | (f.brs ? 1u << 20 : 0u) |
                (static_cast<std::uint32_t>(f.dlc & 0xFu) << 16);
  const unsigned n = bytes_for_dlc(f.dlc, f.fd);
  for (unsigned w = 0; w < 16u; ++w) {
    std::uint32_t word = 0;
    for (unsigned b = 0; b < 4u; ++b) {
      const unsigned k = 4u * w + b;
      if (k < n && k < f.data.size()) word |= static_cast<std::uint32_t>(f.data[k]) << (8u * b);
    }
    ram_[e + 2 + w] = word;
  }
  q.put = (q.put + 1u) % kDepth;
  ++q.fill;
  regs_[kIr] = reg(kIr) | kIrNew[fifo] | (q.fill == kDepth ? kIrFull[fifo] : 0u);
}

std::vector<WireFrame> FdcanModel::transmit() {
  std::vector<WireFrame> out;
  if ((reg(kCccr) & kInit) != 0u || (reg(kPsr) & (1u << 7)) != 0u) return out;
  for (const unsigned b : tx_order_) {
    const std::uintptr_t e = (kTxStart + b * kElement) / 4u;
    WireFrame f;
    const std::uint32_t t0 = ram_[e], t1 = ram_[e + 1];
    f.extended = (t0 & (1u << 30)) != 0u;
    f.remote = (t0 & (1u << 29)) != 0u;
    f.id = f.extended ? t0 & 0x1FFFFFFFu : (t0 >> 18) & 0x7FFu;
    f.fd = (t1 & (1u << 21)) != 0u && (reg(kCccr) & kFdoe) != 0u;
    f.brs = f.fd && (t1 & (1u << 20)) != 0u && (reg(kCccr) & (1u << 9)) != 0u;
    f.dlc = static_cast<std::uint8_t>((t1 >> 16) & 0xFu);
    const unsigned n = bytes_for_dlc(f.dlc, f.fd);
    for (unsigned k = 0; k < n; ++k) {
      f.data.push_back(static_cast<std::uint8_t>(ram_[e + 2 + k / 4u] >> (8u * (k % 4u))));
    }
    out.push_back(f);
    regs_[kTxbrp] = reg(kTxbrp) & ~(1u << b);
    regs_[kTxbto] = reg(kTxbto) | (1u << b);
    tx_get_ = (tx_get_ + 1u) % kDepth;
  }
  tx_order_.clear();
  return out;
}

}  // namespace plantar::test::hw
