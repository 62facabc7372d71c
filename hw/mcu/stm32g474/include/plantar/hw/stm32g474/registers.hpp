// STM32G474 register map: addresses and bit positions from the reference manual RM0440 (Rev 8),
// each with its section, and the NVIC of the Cortex-M4 (PM0214). No vendor headers: every magic
// number is defined here once. Access goes through mmio.hpp (the board, or a host model).
#pragma once

#include <cstdint>

#include "plantar/hw/stm32g474/mmio.hpp"

namespace plantar::hw::stm32g474 {

// ---- memory map (RM0440 §2.2.2, Table 4) ------------------------------------------------
namespace base {
inline constexpr std::uintptr_t kTim2 = 0x40000000u;         // APB1
inline constexpr std::uintptr_t kIwdg = 0x40003000u;         // APB1
inline constexpr std::uintptr_t kSpi2 = 0x40003800u;         // APB1 (gate driver)
inline constexpr std::uintptr_t kSpi3 = 0x40003C00u;         // APB1 (output encoder)
inline constexpr std::uintptr_t kFdcan1 = 0x40006400u;       // APB1
inline constexpr std::uintptr_t kFdcanConfig = 0x40006500u;  // CKDIV (shared by the instances)
inline constexpr std::uintptr_t kPwr = 0x40007000u;          // APB1
inline constexpr std::uintptr_t kSramCan = 0x4000A400u;      // FDCAN message RAM (§44.3.3)
inline constexpr std::uintptr_t kTim1 = 0x40012C00u;         // APB2
inline constexpr std::uintptr_t kSpi1 = 0x40013000u;         // APB2 (motor encoder)
inline constexpr std::uintptr_t kRcc = 0x40021000u;          // AHB1
inline constexpr std::uintptr_t kFlashIf = 0x40022000u;      // AHB1, flash interface
inline constexpr std::uintptr_t kGpioA = 0x48000000u;        // AHB2; ports are 0x400 apart
inline constexpr std::uintptr_t kAdc1 = 0x50000000u;         // AHB2
inline constexpr std::uintptr_t kAdc2 = 0x50000100u;
inline constexpr std::uintptr_t kAdc12Common = 0x50000300u;
inline constexpr std::uintptr_t kFlash = 0x08000000u;  // main flash (§3.3.1, 512 KiB)
// Cortex-M4 system control space (ARMv7-M ARM §B3.2; PM0214 §4)
inline constexpr std::uintptr_t kNvicIser = 0xE000E100u;
inline constexpr std::uintptr_t kNvicIcer = 0xE000E180u;
inline constexpr std::uintptr_t kNvicIspr = 0xE000E200u;
inline constexpr std::uintptr_t kNvicIcpr = 0xE000E280u;
inline constexpr std::uintptr_t kNvicIpr = 0xE000E400u;
inline constexpr std::uintptr_t kScbVtor = 0xE000ED08u;
inline constexpr std::uintptr_t kScbAircr = 0xE000ED0Cu;
}  // namespace base

// ---- interrupt numbers (RM0440 §12.3, Table 97) ------------------------------------------
namespace irq {
inline constexpr unsigned kAdc12 = 18;      // ADC1_2 global
inline constexpr unsigned kFdcan1It0 = 21;  // FDCAN1 interrupt line 0
inline constexpr unsigned kFdcan1It1 = 22;
inline constexpr unsigned kTim1Up = 25;  // TIM1_UP_TIM16
// TIM7_DAC: unused by this board; the joint loop's software interrupt (pended from the ADC
// ISR). The number also exists on the F405 (TIM7), so the QEMU timing image can pend it.
inline constexpr unsigned kJointLoopSoftware = 55;
inline constexpr unsigned kTim6 = 54;    // TIM6_DAC: the IMU board's acquisition timer
inline constexpr unsigned kCount = 102;  // device interrupts (0..101)
}  // namespace irq

// ---- RCC (RM0440 §7.4) -------------------------------------------------------------------
namespace rcc {
inline constexpr Reg kCr = reg(base::kRcc, 0x00);        // §7.4.1
inline constexpr Reg kCfgr = reg(base::kRcc, 0x08);      // §7.4.3
inline constexpr Reg kPllCfgr = reg(base::kRcc, 0x0C);   // §7.4.4
inline constexpr Reg kAhb2Enr = reg(base::kRcc, 0x4C);   // §7.4.16
inline constexpr Reg kApb1Enr1 = reg(base::kRcc, 0x58);  // §7.4.18
inline constexpr Reg kApb2Enr = reg(base::kRcc, 0x60);   // §7.4.20
inline constexpr Reg kCcipr = reg(base::kRcc, 0x88);     // §7.4.26
inline constexpr Reg kCsr = reg(base::kRcc, 0x94);       // §7.4.29
// CR
inline constexpr std::uint32_t kHsiOn = bit(8), kHsiRdy = bit(10), kHseOn = bit(16),
                               kHseRdy = bit(17), kPllOn = bit(24), kPllRdy = bit(25);
// CFGR: SW[1:0], SWS[3:2] (11 = PLL), HPRE[7:4], PPRE1[10:8], PPRE2[13:11]
inline constexpr std::uint32_t kSwPll = 0x3u, kSwsMask = field_mask(2, 2),
                               kSwsPll = field(3u, 2, 2);
// PLLCFGR: PLLSRC[1:0] (11 = HSE), PLLM[7:4] (/M = value+1), PLLN[14:8], PLLREN bit 24,
// PLLR[26:25] (00 = /2)
inline constexpr std::uint32_t kPllSrcHse = 0x3u, kPllREn = bit(24);
// AHB2ENR
inline constexpr std::uint32_t kGpioAEn = bit(0), kGpioBEn = bit(1), kGpioCEn = bit(2),
                               kAdc12En = bit(13);
// APB1ENR1
inline constexpr std::uint32_t kTim2En = bit(0), kSpi2En = bit(14), kSpi3En = bit(15),
                               kFdcanEn = bit(25), kPwrEn = bit(28);
// APB2ENR
inline constexpr std::uint32_t kTim1En = bit(11), kSpi1En = bit(12);
// CCIPR: FDCANSEL[25:24] (10 = PCLK1), ADC12SEL[29:28] (10 = system clock)
inline constexpr std::uint32_t kFdcanSelMask = field_mask(24, 2), kFdcanSelPclk1 = field(2u, 24, 2);
inline constexpr std::uint32_t kAdc12SelMask = field_mask(28, 2), kAdc12SelSys = field(2u, 28, 2);
// CSR: IWDGRSTF bit 29, RMVF bit 23
inline constexpr std::uint32_t kIwdgRstF = bit(29), kRmvF = bit(23);
}  // namespace rcc

// ---- PWR (RM0440 §6.4.5): CR5.R1MODE = 0 selects range 1 boost mode, needed above 150 MHz --
namespace pwr {
inline constexpr Reg kCr5 = reg(base::kPwr, 0x80);
inline constexpr std::uint32_t kR1Mode = bit(8);
}  // namespace pwr

// ---- flash interface (RM0440 §3.7) ---------------------------------------------------------
namespace flash {
inline constexpr Reg kAcr = reg(base::kFlashIf, 0x00);   // §3.7.1
inline constexpr Reg kKeyr = reg(base::kFlashIf, 0x08);  // §3.7.3
inline constexpr Reg kSr = reg(base::kFlashIf, 0x10);    // §3.7.6
inline constexpr Reg kCr = reg(base::kFlashIf, 0x14);    // §3.7.7
inline constexpr std::uint32_t kLatency4Ws = 4u, kPrften = bit(8), kIcen = bit(9), kDcen = bit(10);
inline constexpr std::uint32_t kKey1 = 0x45670123u, kKey2 = 0xCDEF89ABu;
// SR: EOP 0, OPERR 1, PROGERR 3, WRPERR 4, PGAERR 5, SIZERR 6, PGSERR 7, BSY bit 16
inline constexpr std::uint32_t kSrErrors = 0xFAu, kSrEop = bit(0), kSrBsy = bit(16);
// CR: PG 0, PER 1, MER1 2, PNB[9:3], STRT 16, LOCK 31 (category 3 single bank: 2 KiB pages,
// DBANK = 0; §3.3.1 Table 7 of the dual-bank layout is not used)
inline constexpr std::uint32_t kPg = bit(0), kPer = bit(1), kStrt = bit(16), kLock = bit(31);
inline constexpr std::uint32_t kPageSize = 4096u;  // single-bank mode (DBANK = 0): 4 KiB pages
}  // namespace flash

// ---- GPIO (RM0440 §9.4) -----------------------------------------------------------------
namespace gpio {
enum class Port : unsigned { kA = 0, kB = 1, kC = 2 };
constexpr std::uintptr_t port_base(Port p) {
  return base::kGpioA + 0x400u * static_cast<unsigned>(p);
}
constexpr Reg moder(Port p) {
  return reg(port_base(p), 0x00);
}
constexpr Reg ospeedr(Port p) {
  return reg(port_base(p), 0x08);
}
constexpr Reg pupdr(Port p) {
  return reg(port_base(p), 0x0C);
}
constexpr Reg idr(Port p) {
  return reg(port_base(p), 0x10);
}
constexpr Reg bsrr(Port p) {
  return reg(port_base(p), 0x18);
}
constexpr Reg afrl(Port p) {
  return reg(port_base(p), 0x20);
}
constexpr Reg afrh(Port p) {
  return reg(port_base(p), 0x24);
}
inline constexpr std::uint32_t kInput = 0u, kOutput = 1u, kAlternate = 2u, kAnalog = 3u;
inline constexpr std::uint32_t kPullUp = 1u;
}  // namespace gpio

// ---- FDCAN (RM0440 §44.4, register map Table 402) ------------------------------------------
namespace fdcan {
inline constexpr std::uintptr_t kCccr = 0x018, kDbtp = 0x00C, kTest = 0x010, kNbtp = 0x01C,
                                kEcr = 0x040, kPsr = 0x044, kTdcr = 0x048, kIr = 0x050, kIe = 0x054,
                                kIls = 0x058, kIle = 0x05C, kRxgfc = 0x080, kXidam = 0x084,
                                kRxf0s = 0x090, kRxf0a = 0x094, kRxf1s = 0x098, kRxf1a = 0x09C,
                                kTxbc = 0x0C0, kTxfqs = 0x0C4, kTxbrp = 0x0C8, kTxbar = 0x0CC,
                                kTxbcr = 0x0D0, kTxbto = 0x0D4;
// CCCR (§44.4.7)
inline constexpr std::uint32_t kInit = bit(0), kCce = bit(1), kDar = bit(6), kFdoe = bit(8),
                               kBrse = bit(9), kPxhd = bit(12), kTxp = bit(14);
// NBTP (§44.4.8): NTSEG2[6:0], NTSEG1[15:8], NBRP[24:16], NSJW[31:25], all "value - 1"
// DBTP (§44.4.3): DSJW[3:0], DTSEG2[7:4], DTSEG1[12:8], DBRP[20:16], TDC bit 23
inline constexpr std::uint32_t kTdc = bit(23);
// TDCR (§44.4.15): TDCF[6:0], TDCO[14:8]
// ECR (§44.4.13): TEC[7:0], REC[14:8], RP 15, CEL[23:16]
// PSR (§44.4.14): LEC[2:0], ACT[4:3], EP 5, EW 6, BO 7, DLEC[10:8], PXE 14
inline constexpr std::uint32_t kPsrBo = bit(7), kPsrPxe = bit(14);
inline constexpr std::uint32_t kLecNoChange = 7u;  // LEC/DLEC 111: no event since the read
// IR (§44.4.16)
inline constexpr std::uint32_t kIrRf0n = bit(0), kIrRf0l = bit(2), kIrRf1l = bit(5),
                               kIrPea = bit(21), kIrPed = bit(22);
// RXGFC (§44.4.20): RRFE 0, RRFS 1, ANFE[3:2], ANFS[5:4], F1OM 8, F0OM 9, LSS[20:16],
// LSE[27:24]; ANFx = 10: reject non-matching frames
inline constexpr std::uint32_t kRrfe = bit(0), kRrfs = bit(1);
inline constexpr unsigned kAnfeShift = 2, kAnfsShift = 4, kLssShift = 16, kLseShift = 24;
inline constexpr std::uint32_t kAnfReject = 2u;
// RXFnS (§44.4.23): FnFL[3:0], FnGI[9:8], FnPI[17:16], FnF 24, RFnL 25
inline constexpr std::uint32_t kRxfFull = bit(24), kRxfLost = bit(25);
// TXBC (§44.4.27): TFQM bit 24 (0 = FIFO)
// TXFQS (§44.4.28): TFFL[2:0], TFGI[9:8], TFQPI[17:16], TFQF 21
inline constexpr std::uint32_t kTfqf = bit(21);
}  // namespace fdcan

// ---- FDCAN message RAM (RM0440 §44.3.3, Figure 705): fixed layout, 212 words per instance ----
namespace msgram {
inline constexpr std::uintptr_t kInstanceSize = 0x350;  // bytes; FDCAN2 at +0x350, FDCAN3 +0x6A0
inline constexpr std::uintptr_t kStdFilters = 0x000;    // 28 x 1 word
inline constexpr std::uintptr_t kExtFilters = 0x070;    // 8 x 2 words
inline constexpr std::uintptr_t kRxFifo0 = 0x0B0;       // 3 x 18 words
inline constexpr std::uintptr_t kRxFifo1 = 0x188;       // 3 x 18 words
inline constexpr std::uintptr_t kTxEventFifo = 0x260;   // 3 x 2 words
inline constexpr std::uintptr_t kTxBuffers = 0x278;     // 3 x 18 words
inline constexpr unsigned kStdFilterCount = 28, kExtFilterCount = 8, kRxFifoDepth = 3,
                          kTxBufferCount = 3;
inline constexpr std::uintptr_t kElementSize = 18u * 4u;  // 2 header words + 64 data bytes
static_assert(kStdFilters + kStdFilterCount * 4u == kExtFilters);
static_assert(kExtFilters + kExtFilterCount * 8u == kRxFifo0);
static_assert(kRxFifo0 + kRxFifoDepth * kElementSize == kRxFifo1);
static_assert(kRxFifo1 + kRxFifoDepth * kElementSize == kTxEventFifo);
static_assert(kTxEventFifo + 3u * 8u == kTxBuffers);
static_assert(kTxBuffers + kTxBufferCount * kElementSize == kInstanceSize);
// Element header words (§44.3.3 Tables 396 and 398): word 0 ESI 31, XTD 30, RTR 29, ID[28:0]
// (standard id in [28:18]); word 1 (RX) ANMF 31, FIDX[30:24], FDF 21, BRS 20, DLC[19:16],
// RXTS[15:0]; word 1 (TX) MM[31:24], EFC 23, FDF 21, BRS 20, DLC[19:16].
inline constexpr std::uint32_t kXtd = bit(30), kRtr = bit(29), kFdf = bit(21), kBrs = bit(20);
inline constexpr unsigned kStdIdShift = 18, kDlcShift = 16, kFidxShift = 24;
// Standard filter element (§44.3.3 Table 399): SFT[31:30], SFEC[29:27], SFID1[26:16],
// SFID2[10:0]. SFT 00 = range SFID1..SFID2, 01 = dual id (SFID1 or SFID2); SFEC 001 = store
// in RX FIFO 0.
inline constexpr std::uint32_t kSftRange = 0u, kSftDual = 1u, kSfecFifo0 = 1u;
constexpr std::uint32_t standard_filter(std::uint32_t sft, std::uint32_t sfec, std::uint32_t id1,
                                        std::uint32_t id2) {
  return field(sft, 30, 2) | field(sfec, 27, 3) | field(id1, 16, 11) | field(id2, 0, 11);
}
}  // namespace msgram

// ---- TIM1 (RM0440 §28.6, register map Table 254) -------------------------------------------
namespace tim1 {
inline constexpr Reg kCr1 = reg(base::kTim1, 0x00), kCr2 = reg(base::kTim1, 0x04),
                     kDier = reg(base::kTim1, 0x0C), kSr = reg(base::kTim1, 0x10),
                     kEgr = reg(base::kTim1, 0x14), kCcmr1 = reg(base::kTim1, 0x18),
                     kCcmr2 = reg(base::kTim1, 0x1C), kCcer = reg(base::kTim1, 0x20),
                     kCnt = reg(base::kTim1, 0x24), kPsc = reg(base::kTim1, 0x28),
                     kArr = reg(base::kTim1, 0x2C), kRcr = reg(base::kTim1, 0x30),
                     kCcr1 = reg(base::kTim1, 0x34), kCcr2 = reg(base::kTim1, 0x38),
                     kCcr3 = reg(base::kTim1, 0x3C), kCcr4 = reg(base::kTim1, 0x40),
                     kBdtr = reg(base::kTim1, 0x44);
// CR1 (§28.6.1): CEN 0, CMS[6:5] (01 = centre-aligned mode 1), ARPE 7
inline constexpr std::uint32_t kCen = bit(0), kCms1 = field(1u, 5, 2), kArpe = bit(7);
// CR2 (§28.6.2): MMS[6:4] (+ MMS[3] at bit 25); 111 = OC4REF as TRGO
inline constexpr std::uint32_t kMmsMask = field_mask(4, 3) | bit(25), kMmsOc4Ref = field(7u, 4, 3);
// SR / DIER: UIF/UIE 0; EGR: UG 0
inline constexpr std::uint32_t kUif = bit(0), kUg = bit(0);
// CCMRx output compare (§28.6.7): OCxM[6:4] (+ OCxM[3] at bit 16), OCxPE 3; second channel
// of the register +8. 0110 = PWM mode 1 (active while CNT < CCR), 0111 = PWM mode 2.
inline constexpr std::uint32_t kOcPwm1 = 6u, kOcPwm2 = 7u;
constexpr std::uint32_t oc_mode(std::uint32_t mode, unsigned second) {
  return field(mode, 4u + 8u * second, 3) | bit(3u + 8u * second);  // mode + preload
}
// CCER (§28.6.11): CCxE at 4(x-1)
constexpr std::uint32_t cc_enable(unsigned channel) {
  return bit(4u * (channel - 1u));
}
// BDTR (§28.6.21): DTG[7:0], OSSR 11, MOE 15
inline constexpr std::uint32_t kOssr = bit(11), kMoe = bit(15);
}  // namespace tim1

// ---- ADC1/ADC2 (RM0440 §21.7, register map Table 186) --------------------------------------
namespace adc {
inline constexpr std::uintptr_t kIsr = 0x00, kIer = 0x04, kCr = 0x08, kCfgr = 0x0C, kSmpr1 = 0x14,
                                kJsqr = 0x4C, kJdr1 = 0x80;
// ISR (§21.7.1): ADRDY 0, JEOC 5, JEOS 6, JQOVF 10; IER same positions
inline constexpr std::uint32_t kAdrdy = bit(0), kJeoc = bit(5), kJeos = bit(6);
// CR (§21.7.3): ADEN 0, ADDIS 1, JADSTART 3, ADVREGEN 28, DEEPPWD 29, ADCALDIF 30, ADCAL 31
inline constexpr std::uint32_t kAden = bit(0), kJadstart = bit(3), kAdvregen = bit(28),
                               kDeeppwd = bit(29), kAdcal = bit(31);
// CFGR (§21.7.4): JQDIS bit 31 (1: injected queue disabled, JSQR reused every trigger)
inline constexpr std::uint32_t kJqdis = bit(31);
// JSQR (§21.7.16): JL[1:0] (length - 1), JEXTSEL[6:2] (00000 = TIM1_TRGO, Table 163),
// JEXTEN[8:7] (01 = rising edge), JSQ1[13:9], JSQ2[19:15], JSQ3[25:21], JSQ4[31:27]
inline constexpr std::uint32_t kJextselTim1Trgo = 0u, kJextenRising = field(1u, 7, 2);
constexpr std::uint32_t jsq(unsigned rank, std::uint32_t channel) {
  return field(channel, 9u + 6u * (rank - 1u), 5);
}
// Common (§21.8): CCR at +0x08: DUAL[4:0] (00101 = injected simultaneous only), CKMODE[17:16]
inline constexpr Reg kCommonCcr = reg(base::kAdc12Common, 0x08);
inline constexpr std::uint32_t kDualInjectedSimultaneous = 0x05u;
inline constexpr std::uint32_t kCkmodeHclkDiv4 = field(3u, 16, 2);
}  // namespace adc

// ---- SPI (RM0440 §39.6) -----------------------------------------------------------------
namespace spi {
constexpr Reg cr1(std::uintptr_t b) {
  return reg(b, 0x00);
}
constexpr Reg cr2(std::uintptr_t b) {
  return reg(b, 0x04);
}
constexpr Reg sr(std::uintptr_t b) {
  return reg(b, 0x08);
}
constexpr Reg dr(std::uintptr_t b) {
  return reg(b, 0x0C);
}
// CR1: CPHA 0, CPOL 1, MSTR 2, BR[5:3], SPE 6, SSI 8, SSM 9
inline constexpr std::uint32_t kCpha = bit(0), kMstr = bit(2), kSpe = bit(6), kSsi = bit(8),
                               kSsm = bit(9);
constexpr std::uint32_t baud_div(std::uint32_t code) {
  return field(code, 3, 3);
}  // f/2^(c+1)
// CR2: DS[11:8] (1111 = 16 bit)
inline constexpr std::uint32_t kDs16 = field(0xFu, 8, 4);
// SR: RXNE 0, TXE 1, BSY 7
inline constexpr std::uint32_t kRxne = bit(0), kTxe = bit(1), kBsy = bit(7);
}  // namespace spi

// ---- IWDG (RM0440 §42.4) ----------------------------------------------------------------
namespace iwdg {
inline constexpr Reg kKr = reg(base::kIwdg, 0x00), kPr = reg(base::kIwdg, 0x04),
                     kRlr = reg(base::kIwdg, 0x08), kSr = reg(base::kIwdg, 0x0C);
inline constexpr std::uint32_t kStart = 0xCCCCu, kReload = 0xAAAAu, kUnlock = 0x5555u;
}  // namespace iwdg

}  // namespace plantar::hw::stm32g474
