#!/usr/bin/env python3
"""Generates the header-only constexpr C++ codec from the DBC (python3 standard library only).

    gen_codec.py plantar.dbc OUT_HEADER

The DBC is the single source of truth: every message of it becomes a struct with fields in
physical units, an encode() and a decode() with range checks from the DBC's [min|max], the E2E
CRC for messages with BA_ "PlantarE2E" 1, and metadata tables (kInfo, kSignals) that tests
compare against an independent parse of the DBC. Only what the protocol uses is supported
(Intel byte order, standard ids, no multiplexing); anything else is a generation error, so an
unsupported DBC change fails the build instead of producing a wrong codec.
"""

import re
import sys
from fractions import Fraction
from math import ceil, floor

BO_RE = re.compile(r"^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)")
SG_RE = re.compile(
    r"^\s*SG_\s+(\w+)\s*(\S*)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*"
    r"\[([^|]+)\|([^\]]+)\]\s*\"([^\"]*)\"\s*(.*)$")
VAL_RE = re.compile(r"^VAL_\s+(\d+)\s+(\w+)\s+(.*);\s*$")
VAL_ITEM_RE = re.compile(r"(-?\d+)\s+\"([^\"]*)\"")
BA_BO_RE = re.compile(r"^BA_\s+\"(\w+)\"\s+BO_\s+(\d+)\s+(\S+)\s*;")
BA_DEF_DEF_RE = re.compile(r"^BA_DEF_DEF_\s+\"(\w+)\"\s+(\S+)\s*;")

FRAME_FORMAT_FD = {14, 15}
CXX_INT_TYPES = [("std::uint8_t", 0, 2**8 - 1), ("std::int8_t", -2**7, 2**7 - 1),
                 ("std::uint16_t", 0, 2**16 - 1), ("std::int16_t", -2**15, 2**15 - 1),
                 ("std::uint32_t", 0, 2**32 - 1), ("std::int32_t", -2**31, 2**31 - 1),
                 ("std::uint64_t", 0, 2**64 - 1), ("std::int64_t", -2**63, 2**63 - 1)]


class GenError(Exception):
    pass


def camel(name):
    return "".join(part[:1].upper() + part[1:] for part in re.split(r"[_\s]+", name) if part)


def parse_dbc(path):
    messages, by_id, defaults = [], {}, {}
    current = None
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if m := BO_RE.match(line):
                current = dict(id=int(m[1]), name=m[2], length=int(m[3]), sender=m[4],
                               signals=[], attrs={}, line=lineno)
                messages.append(current)
                by_id[current["id"]] = current
            elif m := SG_RE.match(line):
                if current is None:
                    raise GenError(f"{path}:{lineno}: SG_ outside BO_")
                if m[2]:
                    raise GenError(f"{path}:{lineno}: multiplexing is not supported")
                if m[5] != "1":
                    raise GenError(f"{path}:{lineno}: Motorola byte order is not supported")
                current["signals"].append(dict(
                    name=m[1], start=int(m[3]), length=int(m[4]), signed=m[6] == "-",
                    factor_s=m[7].strip(), offset_s=m[8].strip(), min_s=m[9].strip(),
                    max_s=m[10].strip(), unit=m[11], values=None, line=lineno))
            elif line.strip() == "":
                current = None
            elif m := VAL_RE.match(line):
                values = [(int(v), d) for v, d in VAL_ITEM_RE.findall(m[3])]
                sig = find_signal(by_id, int(m[1]), m[2], path, lineno)
                sig["values"] = values
            elif m := BA_BO_RE.match(line):
                if int(m[2]) not in by_id:
                    raise GenError(f"{path}:{lineno}: BA_ for unknown message {m[2]}")
                by_id[int(m[2])]["attrs"][m[1]] = m[3].strip('"')
            elif m := BA_DEF_DEF_RE.match(line):
                defaults[m[1]] = m[2].strip('"')
    for msg in messages:
        for key, value in defaults.items():
            msg["attrs"].setdefault(key, value)
    return messages


def find_signal(by_id, msg_id, name, path, lineno):
    msg = by_id.get(msg_id)
    for sig in (msg or {}).get("signals", []):
        if sig["name"] == name:
            return sig
    raise GenError(f"{path}:{lineno}: VAL_ for unknown signal {msg_id} {name}")


def smallest_int_type(lo, hi):
    for cxx, tlo, thi in CXX_INT_TYPES:
        if tlo <= lo and hi <= thi:
            return cxx, tlo, thi
    raise GenError(f"no integer type holds [{lo}, {hi}]")


def analyse_signal(msg, sig):
    """Adds the derived facts the code generation needs (exact rational arithmetic)."""
    factor, offset = Fraction(sig["factor_s"]), Fraction(sig["offset_s"])
    minimum, maximum = Fraction(sig["min_s"]), Fraction(sig["max_s"])
    where = f'{msg["name"]}.{sig["name"]} (line {sig["line"]})'
    if factor <= 0:
        raise GenError(f"{where}: factor must be > 0")
    n = sig["length"]
    if sig["start"] + n > msg["length"] * 8:
        raise GenError(f"{where}: signal exceeds the {msg['length']}-byte payload")
    bits_lo, bits_hi = ((-2**(n - 1), 2**(n - 1) - 1) if sig["signed"] else (0, 2**n - 1))
    # DBC limits are decimal text (e.g. 32767 * factor printed with 16 digits): allow a
    # millionth of a raw step so a limit that is meant to sit on a raw value does.
    slack = Fraction(1, 10**6)
    raw_min = max(bits_lo, ceil((minimum - offset) / factor - slack))
    raw_max = min(bits_hi, floor((maximum - offset) / factor + slack))
    if raw_min > raw_max:
        raise GenError(f"{where}: [min|max] holds no raw value")
    integral = factor == 1 and offset.denominator == 1
    if sig["values"] is not None:
        kind = "enum"
    elif n == 1 and integral and offset == 0 and not sig["signed"]:
        kind = "bool"
    elif integral:
        kind = "int"
    else:
        kind = "float"
    sig.update(factor=factor, offset=offset, raw_min=raw_min, raw_max=raw_max,
               bits_lo=bits_lo, bits_hi=bits_hi, kind=kind)
    if kind in ("int", "enum"):
        phys_lo, phys_hi = raw_min + int(offset), raw_max + int(offset)
        sig["cxx"], sig["type_lo"], sig["type_hi"] = smallest_int_type(phys_lo, phys_hi)
        sig["phys_lo"], sig["phys_hi"] = phys_lo, phys_hi


def analyse(messages):
    function_codes = {}
    for msg in messages:
        attrs = msg["attrs"]
        msg["fd"] = int(attrs.get("VFrameFormat", "0")) in FRAME_FORMAT_FD
        msg["brs"] = msg["fd"] and attrs.get("CANFD_BRS", "0") == "1"
        msg["cycle_ms"] = int(attrs.get("GenMsgCycleTime", "0"))
        msg["addressed"] = attrs.get("PlantarNodeAddressed", "0") == "1"
        msg["e2e"] = attrs.get("PlantarE2E", "0") == "1"
        if msg["id"] > 0x7FF or msg["id"] % 64 != 0:
            raise GenError(f'{msg["name"]}: base id must be a multiple of 64 below 0x800')
        if msg["id"] // 64 in function_codes:
            raise GenError(f'{msg["name"]}: function code taken by {function_codes[msg["id"] // 64]}')
        function_codes[msg["id"] // 64] = msg["name"]
        if msg["length"] > 8 and not msg["fd"]:
            raise GenError(f'{msg["name"]}: more than 8 bytes needs VFrameFormat StandardCAN_FD')
        for sig in msg["signals"]:
            analyse_signal(msg, sig)
        if msg["e2e"]:
            names = {s["name"]: s for s in msg["signals"]}
            crc, counter = names.get("crc"), names.get("alive_counter")
            if not crc or (crc["start"], crc["length"]) != (0, 8) or not counter or \
                    (counter["start"], counter["length"]) != (8, 4):
                raise GenError(f'{msg["name"]}: E2E needs crc 0|8 and alive_counter 8|4')
    assign_enum_names(messages)


def assign_enum_names(messages):
    """One C++ enum per distinct value table, named after the signal without slot prefixes."""
    tables = {}
    for msg in messages:
        for sig in msg["signals"]:
            if sig["values"] is None:
                continue
            base = camel(re.sub(r"^(slot\d+|j\d+)_", "", re.sub(r"^imu\d+_", "imu_", sig["name"])))
            key = tuple(sig["values"])
            if tables.get(base, key) != key:
                base = msg["name"] + base
            tables[base] = key
            sig["enum"] = base
    return tables


def cxx_float(text):
    value = str(Fraction(text)) if "/" in text else text
    if "e" not in value.lower() and "." not in value:
        value += ".0"
    return value + "F"


def field_type(sig):
    return {"enum": sig.get("enum"), "bool": "bool", "float": "float"}.get(sig["kind"], sig.get("cxx"))


def gen_enums(messages, out):
    done = set()
    for msg in messages:
        for sig in msg["signals"]:
            if sig["values"] is None or sig["enum"] in done:
                continue
            done.add(sig["enum"])
            out.append(f'enum class {sig["enum"]} : {sig["cxx"]} {{')
            for value, desc in sig["values"]:
                out.append(f"  k{camel(desc)} = {value},")
            out.append("};\n")
            # The DBC's VAL_ text of a value, for logs and alarms ("" when not in the table).
            out.append(f'constexpr const char* value_name({sig["enum"]} v) {{')
            out.append("  switch (v) {")
            for value, desc in sig["values"]:
                out.append(f'    case {sig["enum"]}::k{camel(desc)}: return "{desc}";')
            out.append("  }")
            out.append('  return "";')
            out.append("}\n")


def is_field(msg, sig):
    return not (msg["e2e"] and sig["name"] == "crc")


def gen_struct(index, msg, out):
    name = msg["name"]
    out.append(f'// {name}: base id 0x{msg["id"]:03X}, {msg["length"]} bytes, '
               f'{"CAN FD" if msg["fd"] else "classic"}, '
               f'{"every " + str(msg["cycle_ms"]) + " ms" if msg["cycle_ms"] else "event"}'
               f'{", E2E" if msg["e2e"] else ""} (DBC line {msg["line"]}).')
    out.append(f"struct {name} {{")
    out.append(f"  static constexpr MessageKind kKind = MessageKind::k{name};")
    out.append(f'  static constexpr MessageInfo kInfo{{"{name}", 0x{msg["id"]:03X}U, {msg["length"]}, '
               f'{str(msg["fd"]).lower()}, {str(msg["brs"]).lower()}, {msg["cycle_ms"]}, '
               f'{str(msg["addressed"]).lower()}, {str(msg["e2e"]).lower()}, '
               f'{str(msg["sender"] != "Host").lower()}}};')
    out.append(f'  static constexpr std::array<SignalInfo, {len(msg["signals"])}> kSignals{{{{')
    for sig in msg["signals"]:
        out.append(f'      SignalInfo{{"{sig["name"]}", {sig["start"]}, {sig["length"]}, true, '
                   f'{str(sig["signed"]).lower()}, {float(sig["factor"])!r}, {float(sig["offset"])!r}, '
                   f'{float(Fraction(sig["min_s"]))!r}, {float(Fraction(sig["max_s"]))!r}, "{sig["unit"]}"}},')
    out.append("  }};")
    for sig in msg["signals"]:
        if is_field(msg, sig):
            init = {"enum": "{}", "bool": "false", "float": "0.0F"}.get(sig["kind"], "0")
            if sig["kind"] in ("int", "enum") and not sig["phys_lo"] <= 0 <= sig["phys_hi"]:
                init = (f'{sig["phys_lo"]}' if sig["kind"] == "int" else
                        f'static_cast<{sig["enum"]}>({sig["phys_lo"]})')
            elif sig["kind"] == "enum":
                init = "{}"
            unit = f'  // [{sig["min_s"]}, {sig["max_s"]}] {sig["unit"]}'.rstrip()
            out.append(f'  {field_type(sig)} {sig["name"]}{{{init if init != "{}" else ""}}};{unit}')
    out.append("};\n")


def range_condition(sig, expr):
    """C++ condition that is true when the physical value `expr` is out of range (or None)."""
    if sig["kind"] == "bool":
        return None
    if sig["kind"] == "float":
        # Accept what rounds to a raw value inside [min|max] (so every decoded value re-encodes);
        # the negated form also rejects NaN.
        lo = (sig["raw_min"] - Fraction(1, 2)) * sig["factor"] + sig["offset"]
        hi = (sig["raw_max"] + Fraction(1, 2)) * sig["factor"] + sig["offset"]
        return f'!({expr} > {float(lo)!r}F && {expr} < {float(hi)!r}F)'
    value = f'static_cast<{sig["cxx"]}>({expr})' if sig["kind"] == "enum" else expr
    parts = []
    if sig["phys_lo"] > sig["type_lo"]:
        parts.append(f'{value} < {int_literal(sig["phys_lo"], sig["cxx"])}')
    if sig["phys_hi"] < sig["type_hi"]:
        parts.append(f'{value} > {int_literal(sig["phys_hi"], sig["cxx"])}')
    return " || ".join(parts) or None


def int_literal(value, cxx):
    if value == -2**63:
        return "INT64_MIN"
    # Small types promote to int, so only 32/64-bit unsigned limits need a U (no sign-compare).
    suffix = "U" if cxx in ("std::uint32_t", "std::uint64_t") else ""
    suffix += "LL" if "64" in cxx else ""
    return f"{value}{suffix}"


def raw_expr_for_encode(sig, field):
    """C++ expression of the raw value (std::int64_t or std::uint64_t) for a range-checked field."""
    if sig["kind"] == "float":
        offset = "" if sig["offset"] == 0 else f' - {cxx_float(sig["offset_s"])}'
        return f'detail::round_to_int(({field}{offset}) / {cxx_float(sig["factor_s"])})', True
    if sig["kind"] == "bool":
        return f"({field} ? 1U : 0U)", False
    value = f'static_cast<{sig["cxx"]}>({field})' if sig["kind"] == "enum" else field
    if sig["cxx"] == "std::uint64_t":
        return value, False
    offset = "" if sig["offset"] == 0 else f' - ({int(sig["offset"])})'
    return f"static_cast<std::int64_t>({value}){offset}", True


def gen_encode(msg, out):
    name = msg["name"]
    node_param = "std::uint8_t node_id" if msg["addressed"] else "std::uint8_t /*node_id*/ = 0"
    out.append(f"// Checks every field against the DBC range, then packs. `out` is untouched on error.")
    out.append(f"constexpr Status encode(const {name}& m, Frame& out, {node_param}) noexcept {{")
    for i, sig in enumerate(msg["signals"]):
        if not is_field(msg, sig):
            continue
        cond = range_condition(sig, f'm.{sig["name"]}')
        if cond:
            out.append(f"  if ({cond}) return {{Error::kOutOfRange, {i}}};")
    out.append("  Frame frame{};")
    node = "node_id" if msg["addressed"] else "0"
    out.append(f"  if (const Status s = detail::start_frame(frame, {name}::kInfo, {node}); !s.ok()) return s;")
    for sig in msg["signals"]:
        if not is_field(msg, sig):
            continue
        expr, is_signed = raw_expr_for_encode(sig, f'm.{sig["name"]}')
        if is_signed:
            clamp_lo, clamp_hi = sig["raw_min"], sig["raw_max"]
            out.append(f'  {{  // {sig["name"]}')
            out.append(f"    std::int64_t raw = {expr};")
            if sig["kind"] == "float":  # float rounding at the range ends must not overflow the bits
                out.append(f"    raw = raw < {clamp_lo}LL ? {clamp_lo}LL : (raw > {clamp_hi}LL ? {clamp_hi}LL : raw);")
            out.append(f'    detail::set_bits_le(frame.data.data(), {sig["start"]}, {sig["length"]}, '
                       f'detail::to_twos_complement(raw, {sig["length"]}));')
            out.append("  }")
        else:
            out.append(f'  detail::set_bits_le(frame.data.data(), {sig["start"]}, {sig["length"]}, '
                       f'static_cast<std::uint64_t>({expr}));')
    out.append(f"  detail::finish_frame(frame, {name}::kInfo);")
    out.append("  out = frame;")
    out.append("  return {};")
    out.append("}\n")


def gen_decode(msg, out):
    name = msg["name"]
    out.append("// Checks id, length, format, E2E CRC and every raw value's range, then unpacks.")
    out.append("// `out` is untouched on error.")
    out.append(f"constexpr Status decode(const Frame& in, {name}& out) noexcept {{")
    out.append(f"  if (const Status s = detail::check_frame(in, {name}::kInfo); !s.ok()) return s;")
    out.append(f"  {name} m{{}};")
    for i, sig in enumerate(msg["signals"]):
        if not is_field(msg, sig):
            continue
        bits = f'detail::get_bits_le(in.data.data(), {sig["start"]}, {sig["length"]})'
        f = sig["name"]
        out.append(f"  {{  // {f}")
        if sig["signed"]:
            out.append(f'    const std::int64_t raw = detail::sign_extend({bits}, {sig["length"]});')
            lo_needed, hi_needed = sig["raw_min"] > sig["bits_lo"], sig["raw_max"] < sig["bits_hi"]
            lo_lit, hi_lit = f'{sig["raw_min"]}LL', f'{sig["raw_max"]}LL'
        else:
            out.append(f"    const std::uint64_t raw = {bits};")
            lo_needed, hi_needed = sig["raw_min"] > 0, sig["raw_max"] < sig["bits_hi"]
            lo_lit, hi_lit = f'{sig["raw_min"]}ULL', f'{sig["raw_max"]}ULL'
        conds = ([f"raw < {lo_lit}"] if lo_needed else []) + ([f"raw > {hi_lit}"] if hi_needed else [])
        if conds:
            out.append(f'    if ({" || ".join(conds)}) return {{Error::kOutOfRange, {i}}};')
        if sig["kind"] == "float":
            offset = "" if sig["offset"] == 0 else f' + {cxx_float(sig["offset_s"])}'
            out.append(f'    m.{f} = static_cast<float>(raw) * {cxx_float(sig["factor_s"])}{offset};')
        elif sig["kind"] == "bool":
            out.append(f"    m.{f} = raw != 0;")
        else:
            offset = "" if sig["offset"] == 0 else f' + ({int(sig["offset"])})'
            value = (f"raw" if not offset else f"static_cast<std::int64_t>(raw){offset}")
            out.append(f'    m.{f} = static_cast<{field_type(sig)}>({value});')
        out.append("  }")
    out.append("  out = m;")
    out.append("  return {};")
    out.append("}\n")


def gen_accessors(msg, out):
    """Generic per-signal access by index (tests, tools); double so 64-bit integers survive."""
    name = msg["name"]
    out.append(f"// Field `index` of kSignals as a double (crc: not a field, returns 0).")
    out.append(f"constexpr double get_signal(const {name}& m, std::size_t index) noexcept {{")
    out.append("  switch (index) {")
    for i, sig in enumerate(msg["signals"]):
        if is_field(msg, sig):
            value = f'm.{sig["name"]}'
            if sig["kind"] == "enum":
                value = f'static_cast<{sig["cxx"]}>({value})'
            elif sig["kind"] == "bool":
                value = f"({value} ? 1 : 0)"
            out.append(f"    case {i}: return static_cast<double>({value});")
    out.append("    default: return 0.0;")
    out.append("  }")
    out.append("}\n")
    out.append(f"// Sets field `index` from a double inside the DBC range; false otherwise (or for crc).")
    out.append(f"constexpr bool set_signal({name}& m, std::size_t index, double value) noexcept {{")
    out.append(f"  if (index >= {name}::kSignals.size()) return false;")
    out.append(f"  const SignalInfo& info = {name}::kSignals[index];")
    out.append("  const double half_step = info.factor / 2.0;")
    out.append("  if (!(value > info.minimum - half_step && value < info.maximum + half_step)) return false;")
    out.append("  switch (index) {")
    for i, sig in enumerate(msg["signals"]):
        if is_field(msg, sig):
            if sig["kind"] == "enum":
                rhs = f'static_cast<{sig["enum"]}>(static_cast<{sig["cxx"]}>(value))'
            elif sig["kind"] == "bool":
                rhs = "value != 0.0"
            else:
                rhs = f"static_cast<{field_type(sig)}>(value)"
            if sig["kind"] in ("int", "enum"):  # the cast is only defined inside the type's range
                lo, hi = float(sig["type_lo"] - 1), float(sig["type_hi"] + 1)
                out.append(f'    case {i}: if (!(value > {lo!r} && value < {hi!r})) return false; '
                           f'm.{sig["name"]} = {rhs}; return true;')
                continue
            out.append(f'    case {i}: m.{sig["name"]} = {rhs}; return true;')
    out.append("    default: return false;")
    out.append("  }")
    out.append("}\n")


def gen_dispatch(messages, out):
    out.append("// Decodes any frame of the protocol and calls visit(message, node_id) on success.")
    out.append("// Unknown ids, wrong lengths, bad values and CRC errors come back as a typed Status.")
    out.append("template <typename Visitor>")
    out.append("constexpr Status decode_any(const Frame& in, Visitor&& visit) noexcept {")
    out.append("  if (in.id > kStandardIdMask) return {Error::kUnknownId};")
    out.append("  const auto node_id = static_cast<std::uint8_t>(in.id & kNodeIdMask);")
    out.append("  switch (in.id >> 6U) {")
    for msg in messages:
        out.append(f'    case {msg["id"] // 64}: {{')
        out.append(f'      {msg["name"]} m{{}};')
        out.append("      const Status s = decode(in, m);")
        out.append("      if (s.ok()) visit(m, node_id);")
        out.append("      return s;")
        out.append("    }")
    out.append("    default: return {Error::kUnknownId};")
    out.append("  }")
    out.append("}\n")
    out.append("// Every message type, for code that iterates over the protocol (tests, tools).")
    out.append("template <template <typename...> class List>")
    out.append("using ForAllMessages = List<" + ", ".join(m["name"] for m in messages) + ">;\n")
    out.append(f"inline constexpr std::array<MessageInfo, {len(messages)}> kMessages{{{{")
    for msg in messages:
        out.append(f'    {msg["name"]}::kInfo,')
    out.append("}};\n")


def generate(messages, dbc_name):
    out = [f"// GENERATED by can_defs/gen_codec.py from {dbc_name}. Do not edit: edit the DBC.",
           "#pragma once", "", "#include <array>", "#include <cstddef>", "#include <cstdint>", "",
           "#include <plantar/can/codec_support.hpp>", "", "namespace plantar::can {", ""]
    out.append("enum class MessageKind : std::uint8_t {")
    out += [f'  k{m["name"]},' for m in messages]
    out.append("};\n")
    gen_enums(messages, out)
    for i, msg in enumerate(messages):
        gen_struct(i, msg, out)
        gen_encode(msg, out)
        gen_decode(msg, out)
        gen_accessors(msg, out)
    gen_dispatch(messages, out)
    out.append("}  // namespace plantar::can")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        messages = parse_dbc(argv[1])
        analyse(messages)
        text = generate(messages, argv[1].split("/")[-1])
    except GenError as e:
        print(f"gen_codec.py: error: {e}", file=sys.stderr)
        return 1
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
