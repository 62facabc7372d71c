// An independent, deliberately simple DBC reader for the tests (std::regex, no shared code
// with can_defs/gen_codec.py), so the generated codec is checked against a second reading of
// the DBC rather than against itself.
#pragma once

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace plantar::can::test {

struct DbcSignal {
  std::string name;
  int start = 0;
  int length = 0;
  bool little_endian = true;
  bool is_signed = false;
  double factor = 1;
  double offset = 0;
  double minimum = 0;
  double maximum = 0;
  std::string unit;
};

struct DbcMessage {
  unsigned id = 0;
  std::string name;
  int length = 0;
  std::vector<DbcSignal> signals;
  std::map<std::string, std::string> attributes;
};

inline std::map<std::string, DbcMessage> parse_dbc_for_test(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, DbcMessage> messages;
  std::map<unsigned, std::string> names;
  const std::regex bo(R"re(^BO_ (\d+) (\w+): (\d+) \w+)re");
  const std::regex sg(
      R"re(^ SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\) \[([^|]+)\|([^\]]+)\] "([^"]*)")re");
  const std::regex ba(R"re(^BA_ "(\w+)" BO_ (\d+) (\S+);)re");
  std::string line;
  DbcMessage* current = nullptr;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, bo)) {
      DbcMessage msg;
      msg.id = static_cast<unsigned>(std::stoul(m[1]));
      msg.name = m[2];
      msg.length = std::stoi(m[3]);
      names[msg.id] = msg.name;
      current = &(messages[msg.name] = msg);
    } else if (current != nullptr && std::regex_search(line, m, sg)) {
      DbcSignal s;
      s.name = m[1];
      s.start = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.minimum = std::stod(m[8]);
      s.maximum = std::stod(m[9]);
      s.unit = m[10];
      current->signals.push_back(s);
    } else if (std::regex_search(line, m, ba)) {
      messages[names.at(static_cast<unsigned>(std::stoul(m[2])))].attributes[m[1]] = m[3];
    } else if (line.empty()) {
      current = nullptr;
    }
  }
  return messages;
}

}  // namespace plantar::can::test
