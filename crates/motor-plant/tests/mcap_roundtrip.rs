//! An MCAP log written from a run reads back with the mcap crate.

mod common;

use std::collections::BTreeMap;

use common::Pi;
use motor_plant::mcap_log::{McapFile, TOPICS, write_run};
use motor_plant::{DriveParams, PlantSpec, Scenario, simulate};

#[test]
fn run_reads_back_with_channels_counts_and_values() {
    let sc = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        dt: 1e-3,
        substeps: 5,
        duration: 0.2,
        ..Scenario::default()
    };
    let mut pi = Pi::new(1.0, 10.0, sc.dt, 12.0);
    let run = simulate(&sc, &mut pi).expect("runs");
    let dir = std::env::temp_dir().join(format!("motor-plant-mcap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("run.mcap");
    let written = write_run(&path, &run).expect("writes");
    assert_eq!(written, path);
    // No temporary file left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());

    let bytes = std::fs::read(&path).expect("reads");
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("has summary");
    let mut topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    topics.sort();
    let mut expect = TOPICS.to_vec();
    expect.sort();
    assert_eq!(topics, expect);
    for c in summary.channels.values() {
        assert_eq!(c.message_encoding, "json");
        assert_eq!(c.schema.as_ref().expect("schema").encoding, "jsonschema");
    }
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, 5 * run.len() as u64);
    assert!(!summary.chunk_indexes.is_empty());
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );

    let mut per_topic: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("stream") {
        let m = m.expect("message");
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("json");
        let t = v["t"].as_f64().expect("t");
        assert_eq!(m.log_time, (t * 1e9).round() as u64);
        assert_eq!(m.publish_time, m.log_time);
        per_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push(v);
    }
    for topic in TOPICS {
        assert_eq!(per_topic[topic].len(), run.len(), "{topic}");
    }
    // serde_json's default float parser may be off by one ulp (the writer
    // is exact), so compare to 1e-15 relative.
    let same = |v: &serde_json::Value, x: f64| {
        let got = v.as_f64().expect("number");
        assert!((got - x).abs() <= 1e-15 * x.abs(), "{got} vs {x}");
    };
    let k = 150;
    let plant = &per_topic["/plant"][k];
    same(&plant["y"], run.y_true[k]);
    same(&plant["states"]["i_a"], run.state(k).expect("state")[0]);
    same(&per_topic["/controller"][k]["u"], run.u[k]);
    same(&per_topic["/controller"][k]["e"], run.e[k]);
    same(&per_topic["/reference"][k]["r"], run.r[k]);
    same(&per_topic["/measurement"][k]["y"], run.y_meas[k]);
    same(&per_topic["/disturbance"][k]["d"], run.d[k]);

    // Streaming writer: dropped unfinished, it leaves nothing behind.
    let p2 = dir.join("live.mcap");
    {
        let mut live = McapFile::create(&p2, &run.state_names).expect("creates");
        live.write_sample(&run.sample(0).expect("sample"))
            .expect("writes");
    }
    assert!(!p2.exists());
    let count = std::fs::read_dir(&dir).expect("dir").count();
    assert_eq!(count, 1, "only run.mcap remains");
    let mut live = McapFile::create(&p2, &run.state_names).expect("creates");
    for k in 0..10 {
        live.write_sample(&run.sample(k).expect("sample"))
            .expect("writes");
    }
    live.finish().expect("finishes");
    let bytes = std::fs::read(&p2).expect("reads");
    assert_eq!(
        mcap::MessageStream::new(&bytes).expect("stream").count(),
        50
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

/// FNV-1a over `bytes`, continuing from `h`.
fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The uncompressed content of a log is pinned: every channel (id, topic,
/// encoding), its schema (name, encoding, text) and every message (channel,
/// sequence, times, JSON text), in the order written, hash to a stored
/// value. The compressed bytes depend on the zstd build; this does not.
#[test]
fn channels_schemas_and_messages_are_pinned() {
    let sc = Scenario {
        plant: PlantSpec::Drive {
            params: DriveParams::default(),
        },
        dt: 1e-3,
        substeps: 5,
        duration: 0.05,
        disturbances: vec![motor_plant::disturbance::DisturbanceSpec::Step {
            at: 0.02,
            amplitude: 1e-3,
        }],
        ..Scenario::default()
    };
    let mut pi = Pi::new(1.0, 10.0, sc.dt, 12.0);
    let run = simulate(&sc, &mut pi).expect("runs");
    let bytes = motor_plant::mcap_log::write_run_to(std::io::Cursor::new(Vec::new()), &run)
        .expect("writes")
        .into_inner();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for m in mcap::MessageStream::new(&bytes).expect("stream") {
        let m = m.expect("message");
        let c = &m.channel;
        h = fnv(h, &c.id.to_le_bytes());
        h = fnv(h, c.topic.as_bytes());
        h = fnv(h, c.message_encoding.as_bytes());
        let schema = c.schema.as_ref().expect("schema");
        h = fnv(h, schema.name.as_bytes());
        h = fnv(h, schema.encoding.as_bytes());
        h = fnv(h, &schema.data);
        h = fnv(h, &m.sequence.to_le_bytes());
        h = fnv(h, &m.log_time.to_le_bytes());
        h = fnv(h, &m.publish_time.to_le_bytes());
        h = fnv(h, &m.data);
    }
    assert_eq!(h, 0xed80_f3d2_80ec_7acf, "{h:#018x}");
}

/// Every signal of the table is logged: the time in every message, each
/// other signal on one of the topics, under a field name of its own there.
#[test]
fn every_signal_has_a_topic_and_a_field_of_its_own() {
    use motor_plant::sim::SIGNALS;
    for s in SIGNALS {
        let topic = s.log.topic;
        assert!(
            (topic.is_empty() && s.name == "t") || TOPICS.contains(&topic),
            "{}: topic {topic:?}",
            s.name
        );
        let same = SIGNALS
            .iter()
            .filter(|o| o.log.field == s.log.field && (o.log.topic == topic || o.name == "t"))
            .count();
        assert_eq!(
            same, 1,
            "{}: field {:?} twice on {topic}",
            s.name, s.log.field
        );
    }
}
