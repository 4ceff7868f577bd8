// Fuzz target: the stored-session decoder (rbplan.store.v1.StoredSession,
// docs/SCALING.md) from raw bytes: what a server reads from SQLite or Redis.
// Anything but a whole, checksummed snapshot must be refused with a status;
// the checksum is recomputed here for a second pass, so that the fuzzer also
// reaches the snapshot's own checks (sizes, finiteness, weights, config).

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_agents.h"
#include "rbplan/store/v1/session_snapshot.pb.h"
#include "server/store/crc32c.h"
#include "server/store/session_snapshot_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rbplan;  // NOLINT: the fuzzer's entry point only
  server::ConfigLimits limits;
  limits.max_particles = 64;
  static const server::SessionSnapshotCodec* codec =
      new server::SessionSnapshotCodec(limits, server::DefaultAgentRestorer(fuzz::Rules()));
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  codec->Decode(bytes).IgnoreError();
  // The same bytes as a snapshot behind a valid envelope.
  store::v1::StoredSession stored;
  stored.set_format_version(server::SessionSnapshotCodec::kFormatVersion);
  stored.set_snapshot(bytes);
  stored.set_crc32c(server::Crc32c(bytes));
  absl::StatusOr<std::shared_ptr<const server::SessionRecord>> record =
      codec->Decode(stored.SerializeAsString());
  // What decodes must encode and decode again to the same bytes.
  if (record.ok()) {
    const std::string encoded = codec->Encode(**record);
    absl::StatusOr<std::shared_ptr<const server::SessionRecord>> again = codec->Decode(encoded);
    if (!again.ok() || codec->Encode(**again) != encoded) __builtin_trap();
  }
  return 0;
}
