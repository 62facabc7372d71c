// The host side of mmio.hpp: routes every register access of the STM32G474 drivers to the
// peripheral models (FDCAN, TIM1, ADC, SPI devices); everything else is plain memory that reads
// back what was written (GPIO, RCC enables). Installed for the lifetime of one test.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "plantar/hw/stm32g474/mmio.hpp"

namespace plantar::test::hw {

class PeripheralModel {
 public:
  virtual ~PeripheralModel() = default;
  virtual bool owns(std::uintptr_t address) const = 0;
  virtual std::uint32_t read(std::uintptr_t address) = 0;
  virtual void write(std::uintptr_t address, std::uint32_t value) = 0;
  virtual std::uint8_t read8(std::uintptr_t address) {
    return static_cast<std::uint8_t>(read(address));
  }
  virtual void write8(std::uintptr_t address, std::uint8_t value) { write(address, value); }
};

template <typename Model>
class ModelAdapter final : public PeripheralModel {
 public:
  explicit ModelAdapter(Model& m) : m_(&m) {}
  bool owns(std::uintptr_t a) const override { return m_->owns(a); }
  std::uint32_t read(std::uintptr_t a) override { return m_->read(a); }
  void write(std::uintptr_t a, std::uint32_t v) override { m_->write(a, v); }
  // Byte accesses reach models that model them (SPI DR); others see word accesses.
  std::uint8_t read8(std::uintptr_t a) override {
    if constexpr (requires { m_->read8(a); }) {
      return m_->read8(a);
    } else {
      return static_cast<std::uint8_t>(m_->read(a));
    }
  }
  void write8(std::uintptr_t a, std::uint8_t v) override {
    if constexpr (requires { m_->write8(a, v); }) {
      m_->write8(a, v);
    } else {
      m_->write(a, v);
    }
  }

 private:
  Model* m_;
};

class ModelBus final : public plantar::hw::stm32g474::MmioBus {
 public:
  ModelBus() { plantar::hw::stm32g474::set_mmio_bus(this); }
  ~ModelBus() override { plantar::hw::stm32g474::set_mmio_bus(nullptr); }
  ModelBus(const ModelBus&) = delete;
  ModelBus& operator=(const ModelBus&) = delete;

  void attach(PeripheralModel& m) { models_.push_back(&m); }
  std::uint32_t read32(std::uintptr_t a) override {
    for (PeripheralModel* m : models_) {
      if (m->owns(a)) return m->read(a);
    }
    const auto it = plain_.find(a);
    return it == plain_.end() ? 0u : it->second;
  }
  void write32(std::uintptr_t a, std::uint32_t v) override {
    for (PeripheralModel* m : models_) {
      if (m->owns(a)) {
        m->write(a, v);
        return;
      }
    }
    plain_[a] = v;
  }
  std::uint8_t read8(std::uintptr_t a) override {
    for (PeripheralModel* m : models_) {
      if (m->owns(a)) return m->read8(a);
    }
    return static_cast<std::uint8_t>(read32(a));
  }
  void write8(std::uintptr_t a, std::uint8_t v) override {
    for (PeripheralModel* m : models_) {
      if (m->owns(a)) {
        m->write8(a, v);
        return;
      }
    }
    plain_[a] = v;
  }
  std::uint32_t plain(std::uintptr_t a) const {
    const auto it = plain_.find(a);
    return it == plain_.end() ? 0u : it->second;
  }

 private:
  std::vector<PeripheralModel*> models_;
  std::map<std::uintptr_t, std::uint32_t> plain_;
};

}  // namespace plantar::test::hw
