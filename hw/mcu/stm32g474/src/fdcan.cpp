// FDCAN driver (fdcan.hpp): RM0440 §44.3 (functional description) and §44.4 (registers).
#include "plantar/hw/stm32g474/fdcan.hpp"

#include "plantar/can/frame.hpp"

namespace plantar::hw::stm32g474 {
namespace {

struct FieldLimits {
  std::uint32_t prescaler_max, seg1_min, seg1_max, seg2_min, seg2_max, sjw_max;
};
// NBTP: NBRP 9 bits, NTSEG1 8 bits, NTSEG2 7 bits, NSJW 7 bits (each "value - 1"; §44.4.8:
// NTSEG1 >= 1 and NTSEG2 >= 1 in their encoded form). DBTP: DBRP 5, DTSEG1 5, DTSEG2 4, DSJW 4.
constexpr FieldLimits kNominal{512u, 2u, 256u, 2u, 128u, 128u};
constexpr FieldLimits kData{32u, 1u, 32u, 1u, 16u, 16u};

bool find_timing(std::uint32_t clock_hz, std::uint32_t rate, std::uint32_t sp_permille,
                 const FieldLimits& lim, FdcanPhaseTiming& out) {
  if (rate == 0u || clock_hz == 0u) {
    return false;
  }
  for (std::uint32_t p = 1u; p <= lim.prescaler_max; ++p) {
    if (clock_hz % (p * rate) != 0u) {
      continue;  // the bit rate must come out exact
    }
    const std::uint32_t total = clock_hz / (p * rate);
    if (total < 1u + lim.seg1_min + lim.seg2_min || total > 1u + lim.seg1_max + lim.seg2_max) {
      continue;
    }
    // Quanta before the sample point (sync + seg1), rounded to the nearest.
    const std::uint32_t before = (total * sp_permille + 500u) / 1000u;
    std::uint32_t seg2 = total - before;
    seg2 = seg2 < lim.seg2_min ? lim.seg2_min : (seg2 > lim.seg2_max ? lim.seg2_max : seg2);
    const std::uint32_t seg1 = total - 1u - seg2;
    if (seg1 < lim.seg1_min || seg1 > lim.seg1_max) {
      continue;
    }
    out = {p, seg1, seg2, seg2 < lim.sjw_max ? seg2 : lim.sjw_max};
    return true;
  }
  return false;
}

std::uint32_t pack_word(const std::uint8_t* bytes, unsigned count) {
  std::uint32_t w = 0;
  for (unsigned i = 0; i < count; ++i) {
    w |= static_cast<std::uint32_t>(bytes[i]) << (8u * i);  // DB0 in bits 7:0 (§44.3.3)
  }
  return w;
}

}  // namespace

bool Fdcan::nominal_timing(std::uint32_t clock_hz, std::uint32_t rate, FdcanPhaseTiming& t,
                           std::uint32_t sample_point_permille) {
  return find_timing(clock_hz, rate, sample_point_permille, kNominal, t);
}

bool Fdcan::data_timing(std::uint32_t clock_hz, std::uint32_t rate, FdcanPhaseTiming& t,
                        std::uint32_t sample_point_permille) {
  return find_timing(clock_hz, rate, sample_point_permille, kData, t);
}

std::uint32_t Fdcan::nbtp_value(const FdcanPhaseTiming& t) {
  return field(t.sjw - 1u, 25, 7) | field(t.prescaler - 1u, 16, 9) | field(t.seg1 - 1u, 8, 8) |
         field(t.seg2 - 1u, 0, 7);
}

std::uint32_t Fdcan::dbtp_value(const FdcanPhaseTiming& t, bool delay_compensation) {
  return (delay_compensation ? fdcan::kTdc : 0u) | field(t.prescaler - 1u, 16, 5) |
         field(t.seg1 - 1u, 8, 5) | field(t.seg2 - 1u, 4, 4) | field(t.sjw - 1u, 0, 4);
}

FdcanInitResult Fdcan::init(const FdcanSettings& s, std::uint32_t polls) {
  FdcanPhaseTiming nominal{};
  FdcanPhaseTiming data{};
  if (!nominal_timing(s.kernel_clock_hz, s.nominal_bit_rate, nominal)) {
    return FdcanInitResult::kNoNominalTiming;
  }
  if (s.fd && !data_timing(s.kernel_clock_hz, s.data_bit_rate, data)) {
    return FdcanInitResult::kNoDataTiming;
  }
  const unsigned elements = s.range_count + (s.id_count + 1u) / 2u;
  if (elements > msgram::kStdFilterCount || (s.id_count > 0u && s.ids == nullptr) ||
      (s.range_count > 0u && s.ranges == nullptr)) {
    return FdcanInitResult::kTooManyIds;
  }
  r(fdcan::kCccr).set(fdcan::kInit);
  if (!wait_for(r(fdcan::kCccr), fdcan::kInit, fdcan::kInit, polls)) {
    return FdcanInitResult::kNoInitAck;
  }
  r(fdcan::kCccr).set(fdcan::kCce);  // configuration registers writable (§44.4.7)
  // Message RAM content is undefined after power-up: clear this instance's 212 words, which also
  // disables every filter element (SFT/SFEC 0).
  for (std::uintptr_t off = 0; off < msgram::kInstanceSize; off += 4u) {
    ram_word(off).write(0u);
  }
  r(fdcan::kNbtp).write(nbtp_value(nominal));
  std::uint32_t cccr = r(fdcan::kCccr).read() & ~(fdcan::kFdoe | fdcan::kBrse | fdcan::kDar);
  if (s.fd) {
    // Transmitter delay compensation at the data sample point (§44.3.2 "transceiver delay
    // compensation"): TDCO in minimum time quanta = (1 + DTSEG1) x DBRP.
    r(fdcan::kDbtp).write(dbtp_value(data, true));
    r(fdcan::kTdcr).write(field((1u + data.seg1) * data.prescaler, 8, 7));
    cccr |= fdcan::kFdoe | (s.bit_rate_switch ? fdcan::kBrse : 0u);
  }
  r(fdcan::kCccr).write(cccr);
  // Filters into RX FIFO 0: range elements first, then dual-id elements (an odd count repeats
  // its last id).
  for (unsigned e = 0; e < s.range_count; ++e) {
    ram_word(msgram::kStdFilters + 4u * e)
        .write(msgram::standard_filter(msgram::kSftRange, msgram::kSfecFifo0,
                                       s.ranges[e].first & can::kStandardIdMask,
                                       s.ranges[e].last & can::kStandardIdMask));
  }
  for (unsigned k = 0; 2u * k < s.id_count; ++k) {
    const std::uint32_t id1 = s.ids[2u * k] & can::kStandardIdMask;
    const std::uint32_t id2 =
        (2u * k + 1u < s.id_count ? s.ids[2u * k + 1u] : s.ids[2u * k]) & can::kStandardIdMask;
    ram_word(msgram::kStdFilters + 4u * (s.range_count + k))
        .write(msgram::standard_filter(msgram::kSftDual, msgram::kSfecFifo0, id1, id2));
  }
  // Non-matching standard and extended frames rejected, remote frames rejected; FIFO 0 blocking
  // (F0OM = 0: a full FIFO loses the new frame and sets RF0L).
  r(fdcan::kRxgfc)
      .write(field(elements, fdcan::kLssShift, 5) | field(0u, fdcan::kLseShift, 4) |
             field(fdcan::kAnfReject, fdcan::kAnfsShift, 2) |
             field(fdcan::kAnfReject, fdcan::kAnfeShift, 2) | fdcan::kRrfs | fdcan::kRrfe);
  r(fdcan::kTxbc).write(0u);         // TX FIFO mode (TFQM = 0)
  r(fdcan::kIr).write(0xFFFFFFFFu);  // clear stale flags (write 1 to clear)
  r(fdcan::kCccr).clear(fdcan::kInit | fdcan::kCce);
  if (!wait_for(r(fdcan::kCccr), fdcan::kInit, 0u, polls)) {
    return FdcanInitResult::kNoNormalAck;
  }
  fd_ = s.fd;
  brs_ = s.fd && s.bit_rate_switch;
  return FdcanInitResult::kOk;
}

bool Fdcan::frame_sendable(const CanFrame& f) const {
  if (f.id > can::kStandardIdMask || !can::is_valid_fd_length(f.length)) {
    return false;
  }
  if (!f.fd) {
    return f.length <= can::kClassicMaxLength && !f.bit_rate_switch;
  }
  return fd_ && (brs_ || !f.bit_rate_switch);
}

bool Fdcan::send(const CanFrame& f) {
  if (!frame_sendable(f) || r(fdcan::kPsr).any(fdcan::kPsrBo) ||
      r(fdcan::kTxfqs).any(fdcan::kTfqf)) {
    ++counters_.tx_refused;
    return false;
  }
  const std::uint32_t put = get_field(r(fdcan::kTxfqs).read(), 16, 2);  // TFQPI
  const std::uintptr_t element = msgram::kTxBuffers + put * msgram::kElementSize;
  ram_word(element).write(field(f.id, msgram::kStdIdShift, 11));
  ram_word(element + 4u)
      .write(field(can::dlc_from_length(f.length), msgram::kDlcShift, 4) |
             (f.fd ? msgram::kFdf : 0u) | (f.bit_rate_switch ? msgram::kBrs : 0u));
  for (unsigned w = 0; 4u * w < f.length; ++w) {
    const unsigned left = f.length - 4u * w;
    ram_word(element + 8u + 4u * w).write(pack_word(&f.data[4u * w], left < 4u ? left : 4u));
  }
  r(fdcan::kTxbar).write(bit(put));  // request transmission of the buffer (§44.4.30)
  ++counters_.sent;
  return true;
}

void Fdcan::count_status_flags() {
  const std::uint32_t ir = r(fdcan::kIr).read();
  const std::uint32_t seen = ir & (fdcan::kIrRf0l | fdcan::kIrPea | fdcan::kIrPed);
  if (seen == 0u) {
    return;
  }
  if ((seen & fdcan::kIrRf0l) != 0u) {
    ++counters_.rx_overruns;
  }
  if ((seen & (fdcan::kIrPea | fdcan::kIrPed)) != 0u) {
    ++counters_.protocol_errors;
  }
  r(fdcan::kIr).write(seen);  // write 1 to clear
}

bool Fdcan::receive(CanFrame& frame) {
  count_status_flags();
  for (;;) {
    const std::uint32_t status = r(fdcan::kRxf0s).read();
    if (get_field(status, 0, 4) == 0u) {  // F0FL: fill level
      return false;
    }
    const std::uint32_t get = get_field(status, 8, 2);  // F0GI
    const std::uintptr_t element = msgram::kRxFifo0 + get * msgram::kElementSize;
    const std::uint32_t r0 = ram_word(element).read();
    const std::uint32_t r1 = ram_word(element + 4u).read();
    const auto dlc = static_cast<std::uint8_t>(get_field(r1, msgram::kDlcShift, 4));
    const bool fd = (r1 & msgram::kFdf) != 0u;
    // Classic DLC 9..15 (8 bytes on the wire, ISO 11898-1) is no length the protocol uses; the
    // filters already reject extended and remote frames, and FD frames cannot reach a classic
    // node (FDOE = 0 answers them with a protocol error).
    const bool bad =
        (r0 & (msgram::kXtd | msgram::kRtr)) != 0u || (!fd && dlc > 8u) || (fd && !fd_);
    if (!bad) {
      frame.id = get_field(r0, msgram::kStdIdShift, 11);
      frame.fd = fd;
      frame.bit_rate_switch = (r1 & msgram::kBrs) != 0u;
      frame.length = can::length_from_dlc(dlc);
      for (unsigned w = 0; 4u * w < frame.length; ++w) {
        const std::uint32_t word = ram_word(element + 8u + 4u * w).read();
        for (unsigned b = 0; b < 4u && 4u * w + b < frame.length; ++b) {
          frame.data[4u * w + b] = static_cast<std::uint8_t>(word >> (8u * b));
        }
      }
    }
    r(fdcan::kRxf0a).write(get);  // frees the element (§44.4.24)
    if (!bad) {
      ++counters_.received;
      return true;
    }
    ++counters_.rx_bad_frames;
  }
}

CanErrorState Fdcan::error_state() const {
  const std::uint32_t ecr = r(fdcan::kEcr).read();
  CanErrorState s{};
  s.tx_error_count = static_cast<std::uint8_t>(get_field(ecr, 0, 8));
  s.rx_error_count = static_cast<std::uint8_t>(get_field(ecr, 8, 7));
  s.bus_off = r(fdcan::kPsr).any(fdcan::kPsrBo);
  s.rx_overruns = counters_.rx_overruns;
  return s;
}

}  // namespace plantar::hw::stm32g474
