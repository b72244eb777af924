// Independent reader check for showc MCAP files, using the TypeScript @mcap/core reader.
// Usage: node read_mcap.mjs FILE.mcap  -> prints one JSON object on stdout:
//   header, per-topic {schema, encoding, count, logTimes, publishTimes, dataSha256},
//   metadata records and attachment names. tests/test_export.py compares it with the
//   Python side. Times are decimal strings (ns, BigInt-exact).
import { createHash } from "node:crypto";
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { decompress } from "fzstd";

// Minimal protobuf walk: the bytes of field `wanted` (wire type 2) of a message.
function protobufBytesField(buf, wanted) {
  let i = 0;
  const varint = () => {
    let shift = 0n;
    let value = 0n;
    for (;;) {
      const b = buf[i++];
      value |= BigInt(b & 0x7f) << shift;
      if ((b & 0x80) === 0) return value;
      shift += 7n;
    }
  };
  while (i < buf.length) {
    const key = Number(varint());
    const field = key >> 3;
    const wire = key & 7;
    if (wire === 0) varint();
    else if (wire === 1) i += 8;
    else if (wire === 5) i += 4;
    else if (wire === 2) {
      const len = Number(varint());
      if (field === wanted) return buf.subarray(i, i + len);
      i += len;
    } else throw new Error(`unsupported protobuf wire type ${wire}`);
  }
  return new Uint8Array(0);
}

const POINTCLOUD_DATA_FIELD = 6; // foxglove.PointCloud: bytes data = 6

const handle = await open(process.argv[2], "r");
try {
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers: { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) },
  });
  const topics = {};
  for (const channel of reader.channelsById.values()) {
    topics[channel.topic] = {
      schema: reader.schemasById.get(channel.schemaId)?.name ?? "",
      encoding: channel.messageEncoding,
      count: 0,
      logTimes: [],
      publishTimes: [],
      dataSha256: [],
    };
  }
  const channels = reader.channelsById;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const t = topics[channels.get(message.channelId).topic];
    t.count += 1;
    t.logTimes.push(message.logTime.toString());
    t.publishTimes.push(message.publishTime.toString());
    if (t.schema === "foxglove.PointCloud") {
      const data = protobufBytesField(message.data, POINTCLOUD_DATA_FIELD);
      t.dataSha256.push(createHash("sha256").update(data).digest("hex"));
    }
  }
  const metadata = {};
  for await (const record of reader.readMetadata()) {
    metadata[record.name] = Object.fromEntries(record.metadata);
  }
  const attachments = [];
  for await (const a of reader.readAttachments({ validateCrcs: true })) {
    attachments.push({ name: a.name, mediaType: a.mediaType, size: a.data.length });
  }
  const statistics = reader.statistics
    ? { messageCount: reader.statistics.messageCount.toString() }
    : null;
  const header = { profile: reader.header.profile, library: reader.header.library };
  process.stdout.write(JSON.stringify({ header, statistics, topics, metadata, attachments }));
} finally {
  await handle.close();
}
