// A Foxglove WebSocket client (@foxglove/ws-protocol, as the Foxglove app speaks it) that prints
// what it sees as JSON lines on stdout, for the live view's tests and benchmark:
//   {"kind":"serverInfo", ...} once, {"kind":"channel", topic, encoding, schemaName,
//   schemaEncoding, schema} per advertised channel, {"kind":"message", topic, logTimeNs,
//   receivedUnixNs, data (base64)} per message received.
// Usage: node client.mjs URL [TOPIC ...]  (no topics: subscribe to every channel). Runs until
// SIGINT / SIGTERM or the server closes; exits 1 when it cannot connect.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, ...wanted] = process.argv.slice(2);
if (!url) {
  console.error("usage: node client.mjs URL [TOPIC ...]");
  process.exit(2);
}
const out = (record) => process.stdout.write(JSON.stringify(record) + "\n");
const nowUnixNs = () =>
  BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e3)) * 1000n;

// foxglove-sdk servers speak the ws-protocol spec under the subprotocol name "foxglove.sdk.v1";
// the package's own name for it, "foxglove.websocket.v1", is offered too.
const client = new FoxgloveClient({
  ws: new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const topics = new Map(); // subscription id -> topic

client.on("serverInfo", (info) => out({ kind: "serverInfo", ...info }));
client.on("advertise", (channels) => {
  for (const channel of channels) {
    out({ kind: "channel", ...channel });
    if (wanted.length === 0 || wanted.includes(channel.topic)) {
      topics.set(client.subscribe(channel.id), channel.topic);
    }
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const received = nowUnixNs();
  const bytes = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
  out({
    kind: "message",
    topic: topics.get(subscriptionId),
    logTimeNs: timestamp.toString(),
    receivedUnixNs: received.toString(),
    data: bytes.toString("base64"),
  });
});
client.on("error", (error) => {
  console.error(`client: ${error?.message ?? error}`);
  process.exitCode = 1;
});
client.on("close", () => process.exit(process.exitCode ?? 0));
for (const signal of ["SIGINT", "SIGTERM"]) {
  process.on(signal, () => {
    client.close();
    setTimeout(() => process.exit(0), 200);
  });
}
