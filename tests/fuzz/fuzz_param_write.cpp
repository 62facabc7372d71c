// libFuzzer: parameter writes as they come over CAN (ParamRequest: index, subindex, value type,
// raw value) into the motor driver's and the IMU board's parameter tables (firmware/node
// parameters.hpp), and a stored parameter set (param_store.hpp) read back from arbitrary bytes.
// Promises checked: a write that is not kOk leaves the object bit for bit as it was; after every
// write the object passes the table's whole check (entries and validator); an accepted write
// reads back as written; a load that is not kOk changes nothing and one that is kOk gives a valid
// object.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "plantar/imu_board/config_defaults.hpp"
#include "plantar/imu_board/parameters.hpp"
#include "plantar/motor_driver/config_defaults.hpp"
#include "plantar/motor_driver/parameters.hpp"
#include "plantar/node/param_store.hpp"

namespace {

using plantar::can::Result;
using plantar::can::ValueType;

// Parameter storage holding the fuzz input.
class BytesStorage : public plantar::hw::ParameterStorage {
 public:
  explicit BytesStorage(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {}
  std::size_t size() const override { return bytes_.size(); }
  bool read(std::size_t offset, std::uint8_t* data, std::size_t length) override {
    if (offset > bytes_.size() || length > bytes_.size() - offset) std::abort();  // out of bounds
    std::memcpy(data, bytes_.data() + offset, length);
    return true;
  }
  bool erase() override { return false; }
  bool write(std::size_t, const std::uint8_t*, std::size_t) override { return false; }

 private:
  std::vector<std::uint8_t> bytes_;
};

template <class Object>
bool same(const Object& a, const Object& b) {
  return std::memcmp(&a, &b, sizeof(Object)) == 0;
}

template <class Object, std::size_t N>
void writes(const plantar::node::ParamTable<Object, N>& table, Object object,
            const std::uint8_t* data, std::size_t size) {
  for (std::size_t at = 0; at + 8 <= size; at += 8) {
    const auto* r = data + at;
    // Half the records name a real entry (index and subindex from the table) so that the
    // range and validator checks are reached, not only "unknown index".
    std::uint16_t index = static_cast<std::uint16_t>(r[0] | (r[1] << 8));
    std::uint8_t subindex = r[2];
    if ((r[3] & 0x80u) != 0) {
      const auto& e = table.entries()[index % N];
      index = e.index;
      subindex = e.subindex;
    }
    const auto type = static_cast<ValueType>(r[3] & 0x7Fu);
    std::uint32_t raw = 0;
    std::memcpy(&raw, r + 4, 4);
    const Object before = object;
    const plantar::node::ParamOutcome o = table.write(object, index, subindex, type, raw);
    if (o.result != Result::kOk && !same(object, before)) std::abort();
    if (o.result == Result::kOk && table.read(object, index, subindex).value_raw != raw) {
      std::abort();
    }
    if (!table.valid(object)) std::abort();
  }
}

template <class Object, std::size_t N>
void load(const plantar::node::ParamTable<Object, N>& table, const Object& defaults,
          const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  // Mostly a well-formed header (magic, version, CRC over the records as given) so the records
  // themselves are exercised; the rest as it comes.
  if (bytes.size() >= plantar::node::kParamHeaderSize && (bytes[14] & 1u) != 0) {
    plantar::node::detail::put_u32(bytes.data(), plantar::node::kParamStoreMagic);
    plantar::node::detail::put_u16(bytes.data() + 4, plantar::node::kParamStoreVersion);
    const std::size_t records = (bytes.size() - plantar::node::kParamHeaderSize) / 8;
    const std::uint16_t count = plantar::node::detail::get_u16(bytes.data() + 6);
    if ((bytes[14] & 2u) != 0 && count > records) {
      plantar::node::detail::put_u16(bytes.data() + 6,
                                     static_cast<std::uint16_t>(records % (N + 1)));
    }
    const std::uint16_t n = plantar::node::detail::get_u16(bytes.data() + 6);
    if (n <= records) {
      std::uint32_t crc = plantar::node::crc32_update(0u, bytes.data() + 16, n * 8u);
      crc = plantar::node::crc32_update(crc, bytes.data() + 6, 2);
      plantar::node::detail::put_u32(bytes.data() + 8, crc);
    }
  }
  BytesStorage storage(bytes);
  Object object = defaults;
  const plantar::node::StoreResult r = plantar::node::load_parameters(table, object, storage);
  if (r != plantar::node::StoreResult::kOk && !same(object, defaults)) std::abort();
  if (r == plantar::node::StoreResult::kOk && !table.valid(object)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0] % 4;
  ++data;
  --size;
  namespace md = plantar::motor_driver;
  namespace ib = plantar::imu_board;
  switch (mode) {
    case 0:
      writes(md::parameter_table(), md::kDefaultConfig, data, size);
      break;
    case 1:
      writes(ib::kParamTable, ib::kDefaultConfig, data, size);
      break;
    case 2:
      load(md::parameter_table(), md::kDefaultConfig, data, size);
      break;
    default:
      load(ib::kParamTable, ib::kDefaultConfig, data, size);
      break;
  }
  return 0;
}
