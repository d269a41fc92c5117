// libFuzzer target: bytes → mcap::recover. recover() may refuse an input only with McapError (not
// an MCAP file); whatever it writes must be a complete file that a strict scan reads, holding
// exactly the messages of the input's valid prefix (as a tolerant scan of the input returns
// them), in order and byte for byte, on the same topics, one channel for each of the input's,
// its attachments, and counting as dropped exactly the unknown records the scan skipped.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_recover.hpp"
#include "mem_file.hpp"

namespace {

using namespace qvsim::mcap;

void require(bool holds, const char* what) {
  if (!holds) {
    std::fprintf(stderr, "mcap recover contract: %s\n", what);
    std::abort();
  }
}

std::string topic_of(const FileContents& f, ChannelId id) {
  const auto it = f.channels.find(id);
  return it == f.channels.end() ? "<missing>" : it->second.topic;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static qvsim::fuzz::MemFile input("mcap_recover_in");
  static qvsim::fuzz::MemFile output("mcap_recover_out");
  input.assign({data, size});
  output.assign({});
  WriterOptions options;
  options.fsync = false;
  options.flush_period = std::chrono::hours(1);  // chunking by size only: no clock in the result
  RecoverResult result;
  try {
    result = recover(input.path(), output.path(), options);
  } catch (const McapError&) {
    return 0;
  }
  const FileContents in = read_file(input.path(), ReadMode::tolerant);
  const FileContents out = read_file(output.path(), ReadMode::strict);  // a McapError here is a finding
  require(out.status.complete, "recovered file is not complete");
  require(result.input_complete == in.status.complete, "input_complete disagrees with a tolerant scan");
  require(result.bytes_dropped == in.status.unreadable_bytes(), "bytes_dropped disagrees with a tolerant scan");
  require(result.messages_kept == out.messages.size(), "messages_kept is not the recovered file's count");
  require(in.messages.size() == out.messages.size(), "recovered file lost or invented messages");
  require(in.channels.size() == out.channels.size(), "recovered file merged or invented channels");
  require(result.records_dropped == in.status.skipped_records, "records_dropped disagrees with a tolerant scan");
  require(in.attachments.size() == out.attachments.size(), "recovered file lost or invented attachments");
  for (std::size_t i = 0; i < in.attachments.size(); ++i) {
    require(in.attachments[i].name == out.attachments[i].name && in.attachments[i].data == out.attachments[i].data,
            "a recovered attachment differs from the input's");
  }
  for (std::size_t i = 0; i < in.messages.size(); ++i) {
    const Message& a = in.messages[i];
    const Message& b = out.messages[i];
    require(a.sequence == b.sequence && a.log_time_ns == b.log_time_ns && a.publish_time_ns == b.publish_time_ns &&
                a.data == b.data,
            "a recovered message differs from the input's");
    require(topic_of(in, a.channel_id) == topic_of(out, b.channel_id), "a recovered message changed topic");
  }
  return 0;
}
