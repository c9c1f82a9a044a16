// Foxglove WebSocket clients for the bridge's integration test, built on the
// official client library (@foxglove/ws-protocol FoxgloveClient over `ws`):
// each decodes what it receives with the schema it was advertised with
// (@foxglove/omgidl-serialization for cdr + omgidl, Ajv for JSON + JSON
// Schema), so the bridge is checked against code that is not ours.
//
// usage: node foxglove_client.mjs --url ws://127.0.0.1:PORT --rig RIG
//          [--duration-s 10] [--clients 1] [--stall 0] [--stall-after-s 1]
//          [--oversize-bytes 0] [--dump FILE]
//   --duration-s  how long to listen; 0: until SIGINT or SIGTERM
//   --clients N   decoding clients (the first checks everything, the others count)
//   --stall N     clients that subscribe to everything and, once they got 50
//                 messages and --stall-after-s passed, stop reading (their
//                 socket paused: TCP backpressure on the bridge)
//   --oversize-bytes N  the first client also sends one text message of N
//                 bytes (over the bridge's --max-message-bytes) and expects an
//                 error status naming its size, the connection staying up
//   --dump FILE   the first client writes the last 400 decoded scene and tf
//                 messages it got, as {"topic", "fields"} JSON lines (what
//                 docs/foxglove_render.py draws)
// The first decoding client also sends malformed text and binary frames and
// expects an error status for each, and checks that every
// FrameTransform of the bucket equals the BucketState of the same rig time,
// and every soil line drawn from a SoilProfile equals that profile.
// stdout: one JSON summary line; exit 1 when a check failed (see "errors").
import pkg from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import Ajv from "ajv";
import WebSocket from "ws";
import { writeFileSync } from "node:fs";

const { FoxgloveClient } = pkg;

function args() {
  const a = { url: "", rig: "rig1", durationS: 10, clients: 1, stall: 0, stallAfterS: 1, oversizeBytes: 0, dump: "" };
  const v = process.argv.slice(2);
  for (let i = 0; i < v.length; i += 2) {
    const k = v[i], x = v[i + 1];
    if (k === "--url") a.url = x;
    else if (k === "--rig") a.rig = x;
    else if (k === "--duration-s") a.durationS = Number(x);
    else if (k === "--clients") a.clients = Number(x);
    else if (k === "--stall") a.stall = Number(x);
    else if (k === "--stall-after-s") a.stallAfterS = Number(x);
    else if (k === "--oversize-bytes") a.oversizeBytes = Number(x);
    else if (k === "--dump") a.dump = x;
    else throw new Error(`unknown argument ${k}`);
  }
  if (!a.url) throw new Error("--url is required");
  return a;
}

const errors = [];
const fail = (msg) => { if (errors.length < 50) errors.push(msg); };

// Every number in a decoded message is finite (bigints are integers).
function checkFinite(value, path, topic) {
  if (typeof value === "number") {
    if (!Number.isFinite(value)) fail(`${topic}: ${path} = ${value}`);
  } else if (ArrayBuffer.isView(value)) {
    for (let i = 0; i < value.length; i++) checkFinite(Number(value[i]), `${path}[${i}]`, topic);
  } else if (Array.isArray(value)) {
    value.forEach((v, i) => checkFinite(v, `${path}[${i}]`, topic));
  } else if (value !== null && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) checkFinite(v, `${path}.${k}`, topic);
  }
}

// NaN is how the IDL says "not given" for a few request fields (SimReset placement).
const mayBeNaN = new Set(["/rq/SimReset"]);

// Decoders by schema, shared by all clients of this process (parsing the IDL
// and compiling the JSON Schema once, not once per client).
const readerCache = new Map();
const ajv = new Ajv({ strict: false, allErrors: false });
function cdrReader(ch) {
  const key = `${ch.schemaName}\n${ch.schema}`;
  if (!readerCache.has(key)) readerCache.set(key, new MessageReader(ch.schemaName, parseIDL(ch.schema)));
  return readerCache.get(key);
}
function jsonValidator(ch) {
  const key = `json\n${ch.schema}`;
  if (!readerCache.has(key)) readerCache.set(key, ajv.compile(JSON.parse(ch.schema)));
  return readerCache.get(key);
}

function startClient(index, opts, role) {
  const ws = new WebSocket(opts.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const st = {
    role, index, serverInfo: null, channels: 0, messages: 0, perTopic: {}, statuses: [],
    decodeErrors: 0, schemaErrors: 0, closed: false, stalled: false, receivedBeforeStall: 0,
    bucketStates: new Map(), bucketTransforms: [], firstBucketStamp: null, logTimeMismatches: 0,
    soilProfiles: new Map(), soilScenes: [],
    bucketArrivals: [], timeFrames: 0, lastTime: null, sceneEntities: new Set(), stallAt: null, dumped: [],
    t0: performance.now(),
  };
  const subs = new Map();  // subscription id -> {topic, decode}
  client.on("error", (e) => fail(`${role}${index}: client error ${e?.message ?? e}`));
  client.on("close", () => { st.closed = true; });
  client.on("serverInfo", (info) => {
    st.serverInfo = info;
    if (role === "decode" && index === 0) {
      // Hostile input: the connection must survive and answer with statuses.
      ws.send("this is { not json");
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: -1, channelId: "x" }] }));
      ws.send(new Uint8Array([0xff, 1, 2, 3]));
      if (opts.oversizeBytes > 0) ws.send("x".repeat(opts.oversizeBytes));
    }
  });
  client.on("status", (s) => st.statuses.push(s));
  client.on("time", (t) => { st.timeFrames++; st.lastTime = t.timestamp; });
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      st.channels++;
      let decode;
      try {
        if (ch.encoding === "cdr") {
          if (ch.schemaEncoding !== "omgidl") throw new Error(`schemaEncoding ${ch.schemaEncoding}`);
          const reader = cdrReader(ch);
          decode = (bytes) => reader.readMessage(bytes);
        } else if (ch.encoding === "json") {
          if (ch.schemaEncoding !== "jsonschema") throw new Error(`schemaEncoding ${ch.schemaEncoding}`);
          const validate = jsonValidator(ch);
          const text = new TextDecoder();
          decode = (bytes) => {
            const v = JSON.parse(text.decode(bytes));
            if (!validate(v)) {
              st.schemaErrors++;
              fail(`${ch.topic}: ${ajv.errorsText(validate.errors)}`);
            }
            return v;
          };
        } else {
          throw new Error(`encoding ${ch.encoding}`);
        }
      } catch (e) {
        fail(`${ch.topic}: cannot build a decoder: ${e.message}`);
        continue;
      }
      const id = client.subscribe(ch.id);
      subs.set(id, { topic: ch.topic, decode });
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    st.messages++;
    const sub = subs.get(subscriptionId);
    if (!sub) { fail(`message on unknown subscription ${subscriptionId}`); return; }
    st.perTopic[sub.topic] = (st.perTopic[sub.topic] ?? 0) + 1;
    if (role === "stall" && !st.stalled && st.messages >= 50 && performance.now() - st.t0 >= opts.stallAfterS * 1000) {
      // Stop reading for good: the bridge's writes to this client back up
      // in TCP and then in its queue. (ws resumes a paused socket when its
      // receiver drains: that resume is disabled too.)
      st.receivedBeforeStall = st.messages;
      st.stalled = true;
      st.stallAt = performance.now();
      ws._socket.pause();
      ws._socket.resume = () => ws._socket;
    }
    if (role !== "decode") return;
    let msg;
    try {
      msg = sub.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (e) {
      st.decodeErrors++;
      fail(`${sub.topic}: decode failed: ${e.message}`);
      return;
    }
    if (index !== 0) return;
    const topicTail = sub.topic.slice(opts.rig.length + 1);
    if (!mayBeNaN.has(topicTail)) checkFinite(msg, "", sub.topic);
    if (topicTail === "/BucketState") {
      const stamp = BigInt(msg.stamp_ns);
      if (timestamp !== stamp) st.logTimeMismatches++;
      st.bucketStates.set(stamp.toString(), msg);
      if (st.firstBucketStamp === null) st.firstBucketStamp = stamp;
      st.bucketArrivals.push(performance.now());
    } else if (topicTail === "/tf" && msg.child_frame_id === `${opts.rig}/bucket`) {
      st.bucketTransforms.push(msg);
    } else if (topicTail === "/SoilProfile") {
      st.soilProfiles.set(BigInt(msg.stamp_ns).toString(), msg);
    } else if (topicTail === "/scene") {
      for (const e of msg.entities) {
        st.sceneEntities.add(e.id);
        if (e.id === "soil") st.soilScenes.push(e);
      }
    }
    if (opts.dump && (topicTail === "/scene" || topicTail === "/tf")) {
      st.dumped.push(JSON.stringify({ topic: sub.topic, log_time_ns: timestamp.toString(), fields: msg }));
      if (st.dumped.length > 800) st.dumped.splice(0, 400);
    }
  });
  return { ws, client, st };
}

async function main() {
  const opts = args();
  const all = [];
  for (let i = 0; i < opts.clients; i++) all.push(startClient(i, opts, "decode"));
  for (let i = 0; i < opts.stall; i++) all.push(startClient(i, opts, "stall"));
  const t0 = performance.now();
  await new Promise((resolve) => {
    if (opts.durationS > 0) setTimeout(resolve, opts.durationS * 1000);
    process.on("SIGINT", resolve);
    process.on("SIGTERM", resolve);
  });

  const first = all[0].st;
  if (!first.serverInfo) fail("no serverInfo");
  const errStatuses = first.statuses.filter((s) => s.level === 2).length;
  const hostile = opts.oversizeBytes > 0 ? 4 : 3;
  if (errStatuses < hostile) fail(`expected an error status for each of ${hostile} malformed messages, got ${errStatuses}`);
  const oversizeStatuses = first.statuses.filter((s) => s.level === 2 && s.message.includes(`${opts.oversizeBytes} bytes exceeds`)).length;
  if (opts.oversizeBytes > 0 && oversizeStatuses !== 1) fail(`expected one status on the oversized message, got ${oversizeStatuses}`);
  if (opts.dump) writeFileSync(opts.dump, first.dumped.slice(-400).join("\n") + "\n");
  if (first.closed) fail("the bridge closed the connection of the client that sent malformed messages");
  // Bucket transforms against the BucketState of the same rig time.
  let matched = 0, checked = 0, unreceived = 0;
  for (const tf of first.bucketTransforms) {
    const stamp = BigInt(tf.timestamp.sec) * 1000000000n + BigInt(tf.timestamp.nsec);
    if (first.firstBucketStamp === null || stamp < first.firstBucketStamp) continue;
    checked++;
    const bs = first.bucketStates.get(stamp.toString());
    // A BucketState this client never got (its queue dropped it: the bridge
    // drops oldest-first per client) cannot be compared; counted, not failed.
    if (!bs) { unreceived++; continue; }
    const dq = Math.abs(tf.rotation.y + Math.sin(bs.theta_rad / 2)) + Math.abs(tf.rotation.w - Math.cos(bs.theta_rad / 2));
    if (tf.translation.x !== bs.x_m || tf.translation.z !== bs.z_m || tf.translation.y !== 0 || dq > 1e-12) {
      fail(`tf at ${stamp}: (${tf.translation.x}, ${tf.translation.z}) vs BucketState (${bs.x_m}, ${bs.z_m}, ${bs.theta_rad})`);
    } else {
      matched++;
    }
  }
  if (matched === 0) fail("no bucket FrameTransform matched a BucketState");
  // Soil lines drawn from a SoilProfile against that profile (its stamp in
  // the entity's metadata): one point per height, exactly, at x0 + i dx
  // (computed on both sides: to 1e-12 m, the bridge's compiler may fuse the
  // multiply-add) and y = 0.
  const onProfile = (p, i, prof, heights) =>
    Math.abs(p.x - (prof.x0_m + i * prof.dx_m)) <= 1e-12 && p.z === heights[i] && p.y === 0;
  let soilMatched = 0;
  for (const e of first.soilScenes) {
    const meta = e.metadata.find((m) => m.key === "soil_profile_stamp_ns");
    if (!meta) continue;  // the flat line of a rig without a profile
    const prof = first.soilProfiles.get(meta.value);
    if (!prof) continue;  // a profile this client's queue dropped
    const pts = e.lines[0]?.points ?? [];
    const heights = Array.from(prof.height_m);
    const same = pts.length === heights.length && heights.length === 128 &&
      pts.every((p, i) => onProfile(p, i, prof, heights));
    if (same) {
      soilMatched++;
    } else {
      const i = pts.findIndex((p, i) => !onProfile(p, i, prof, heights));
      fail(`soil line at ${meta.value} differs from its SoilProfile (${pts.length} points, ${heights.length} heights; ` +
           `first at ${i}: ${JSON.stringify(pts[i])} vs x ${prof.x0_m + i * prof.dx_m} z ${heights[i]})`);
    }
  }
  if (first.soilProfiles.size > 0 && soilMatched === 0) fail("no soil line matched a SoilProfile");
  if (first.logTimeMismatches > 0) fail(`${first.logTimeMismatches} BucketState messages with a log time other than stamp_ns`);
  // Gaps in the first client's BucketState stream while the stalled clients stall.
  let maxGapMs = 0, afterStall = 0;
  const stallAt = Math.min(...all.filter((c) => c.st.role === "stall" && c.st.stallAt).map((c) => c.st.stallAt), Infinity);
  const stalled = all.filter((c) => c.st.role === "stall");
  if (stalled.some((c) => !c.st.stalled)) fail("a stalling client never got 50 messages to stall after");
  for (let i = 1; i < first.bucketArrivals.length; i++) {
    if (!(first.bucketArrivals[i - 1] >= stallAt)) continue;
    afterStall++;
    maxGapMs = Math.max(maxGapMs, first.bucketArrivals[i] - first.bucketArrivals[i - 1]);
  }
  const summary = {
    ok: errors.length === 0,
    errors,
    duration_s: (performance.now() - t0) / 1000,
    matched_bucket_transforms: matched,
    matched_soil_profiles: soilMatched,
    checked_bucket_transforms: checked,
    bucket_transforms_without_their_state: unreceived,
    bucket_states_after_stall: afterStall,
    max_bucket_gap_ms_after_stall: maxGapMs,
    scene_entities: [...first.sceneEntities].sort(),
    time_frames: first.timeFrames,
    error_statuses: errStatuses,
    oversize_statuses: oversizeStatuses,
    clients: all.map((c) => ({
      role: c.st.role, index: c.st.index, channels: c.st.channels, messages: c.st.messages,
      received_before_stall: c.st.receivedBeforeStall, received_after_stall: c.st.messages - c.st.receivedBeforeStall,
      decode_errors: c.st.decodeErrors,
      schema_errors: c.st.schemaErrors, closed: c.st.closed,
      ...(c === all[0] ? { per_topic: c.st.perTopic } : {}),
    })),
  };
  process.stdout.write(JSON.stringify(summary) + "\n");
  for (const c of all) c.ws.terminate();
  process.exit(summary.ok ? 0 : 1);
}

main().catch((e) => {
  process.stdout.write(JSON.stringify({ ok: false, errors: [`${e.stack ?? e}`] }) + "\n");
  process.exit(1);
});
