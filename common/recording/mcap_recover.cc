// Recover: salvaging scan into a fresh writer.
#include "recording/mcap_recover.h"

#include <sys/stat.h>

#include <stdexcept>

#include "recording/mapped_file.h"
#include "recording/mcap_scan.h"

namespace rockex::recording {

RecoveryReport Recover(const std::string& in, const std::string& out, McapWriterOptions options) {
  struct stat si {};
  struct stat so {};
  if (::stat(in.c_str(), &si) == 0 && ::stat(out.c_str(), &so) == 0 && si.st_dev == so.st_dev &&
      si.st_ino == so.st_ino) {
    throw std::invalid_argument("Recover: input and output are the same file: " + in);
  }
  MappedFile file(in);
  RecoveryReport report;
  report.input_bytes = file.bytes().size();

  options.write_through = false;  // the output is rewritten from scratch if this is interrupted
  McapWriter writer(out, options);
  ScanVisitor v;
  v.on_schema = [&](const Schema& s) {
    if (s.id == 0) return;
    try {
      writer.AddSchema(s);
    } catch (const std::invalid_argument& e) {
      report.warnings.push_back(e.what());
    }
  };
  v.on_channel = [&](const Channel& c) {
    Channel copy = c;
    if (copy.schema_id != 0 && writer.schemas().count(copy.schema_id) == 0) {
      report.warnings.push_back("channel " + c.topic + " refers to missing schema " + std::to_string(c.schema_id));
      copy.schema_id = 0;
    }
    try {
      writer.AddChannel(copy);
    } catch (const std::invalid_argument& e) {
      report.warnings.push_back(e.what());
    }
  };
  v.on_message = [&](const MessageView& m) {
    if (writer.channels().count(m.channel_id) == 0) {
      ++report.orphan_messages;
      return;
    }
    writer.Write(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
  };
  ScanResult r = ScanMcap(file.bytes(), v);
  writer.Close();

  report.used_bytes = r.end_offset;
  report.input_complete = r.reached_data_end;
  report.messages = writer.message_count();
  report.schemas = writer.schemas().size();
  report.channels = writer.channels().size();
  report.chunks_complete = r.chunks_complete;
  report.chunks_salvaged = r.chunks_salvaged;
  for (auto& w : r.warnings) report.warnings.push_back(std::move(w));
  return report;
}

}  // namespace rockex::recording
