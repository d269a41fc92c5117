#include "mcap/mcap_recover.hpp"

#include <map>
#include <stdexcept>
#include <system_error>
#include <type_traits>

namespace qvsim::mcap {

RecoverResult recover(const std::filesystem::path& input, const std::filesystem::path& output,
                      WriterOptions options) {
  std::error_code ec;
  if (std::filesystem::equivalent(input, output, ec)) {
    throw std::invalid_argument("recover: output " + output.string() + " is the input file");
  }
  McapReader reader(input, ReadMode::tolerant);
  options.split_size_bytes = 0;
  options.split_duration_ns = 0;

  // The reader returns the Header first (or nothing); its profile carries over, and the library
  // names both writers.
  std::optional<RecordAt> r = reader.next();
  if (r) {
    const Header& h = std::get<Header>(r->record);
    options.profile = h.profile;
    options.library = h.library.empty() ? options.library : h.library + "; recovered by " + options.library;
  }
  McapWriter writer(output, options);

  RecoverResult result;
  std::map<SchemaId, SchemaId> schema_ids;
  std::map<ChannelId, ChannelId> channel_ids;
  auto take = [&](RecordAt& rec_at) {
    std::visit(
        [&](auto& rec) {
          using T = std::decay_t<decltype(rec)>;
          if constexpr (std::is_same_v<T, Schema>) {
            if (rec.id != 0 && !schema_ids.contains(rec.id)) {
              schema_ids[rec.id] = writer.add_schema(rec.name, rec.encoding, rec.data);
              ++result.schemas_kept;
            }
          } else if constexpr (std::is_same_v<T, Channel>) {
            if (!channel_ids.contains(rec.id)) {
              const SchemaId schema = rec.schema_id == 0 ? SchemaId{0} : schema_ids.at(rec.schema_id);
              channel_ids[rec.id] = writer.add_further_channel(rec.topic, schema, rec.message_encoding, rec.metadata);
              ++result.channels_kept;
            }
          } else if constexpr (std::is_same_v<T, Message>) {
            writer.write_message(channel_ids.at(rec.channel_id), rec.sequence, rec.log_time_ns, rec.publish_time_ns,
                                 rec.data);
            ++result.messages_kept;
          } else if constexpr (std::is_same_v<T, Metadata>) {
            writer.write_metadata(rec.name, rec.metadata);
            ++result.metadata_kept;
          } else if constexpr (std::is_same_v<T, Attachment>) {
            writer.write_attachment(std::move(rec));
            ++result.attachments_kept;
          } else if constexpr (std::is_same_v<T, Chunk>) {
            writer.flush();  // keep the input's chunk boundaries
            ++result.chunks_kept;
            ++result.input_chunks[rec.compression];
          } else if constexpr (std::is_same_v<T, OpaqueRecord>) {
            ++result.records_dropped[rec.opcode];
          }
        },
        rec_at.record);
  };
  // The reader has checked every id reference already, so the at() lookups cannot miss.
  while ((r = reader.next())) {
    take(*r);
  }
  writer.close();

  const ScanStatus& status = reader.status();
  result.bytes_dropped = status.unreadable_bytes();
  result.input_complete = status.complete;
  result.stop = status.stop;
  result.output_compression = options.compression;
  return result;
}

}  // namespace qvsim::mcap
