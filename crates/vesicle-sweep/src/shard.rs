//! The one shard writer (and reader) of a sweep dataset: Parquet, one file per shard, written
//! to a temporary file, synced and renamed into place, so a shard file either is complete or
//! does not exist. The CLI (`vesicle sweep`) and the Python package (`vesicle_ks.sweep`, a
//! Dask task per shard) both write through [`encode`] and [`write_atomic`], so the two give
//! the same files.
//!
//! Columns, one row per point: `point` (int64), one float64 column per axis named by its
//! field (`flow.frequency`), `status` (`ok` / `failed`), `message` (null when ok), the
//! analysis's result columns ([`crate::analysis::Analysis::columns`], null when failed),
//! `document` (the point's JSON document), and the provenance `scene_hash`, `method`, `rtol`,
//! `atol`, `dt`, `crate_version`. File metadata: `vesicle_sweep.spec_hash`, `.shard`,
//! `.shards`. Uncompressed (the build carries no codec), no timestamps: the bytes depend only
//! on the rows.
//!
//! Each shard's SHA-256 is recorded beside it when it is written ([`write_shard`]:
//! `_digests/shard-NNNNNN.parquet.sha256`, in `sha256sum`'s format; one file per shard, so
//! Dask tasks writing shards at once never share a file). A shard counts as done, on a restart
//! and for `vesicle sweep plot`, only when [`verify_shard`] passes: its bytes match the
//! digest, and its metadata and `point` column are those of this sweep and this shard.

use crate::analysis::{Cell, ColumnType, Row};
use crate::spec::Sweep;
use parquet::basic::{ConvertedType, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Metadata key of the spec hash.
pub const SPEC_HASH_KEY: &str = "vesicle_sweep.spec_hash";

/// A failure to write or read a shard.
#[derive(Debug)]
pub struct ShardError(pub String);

impl std::fmt::Display for ShardError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ShardError {}

fn fail(what: &str, path: &Path, e: impl std::fmt::Display) -> ShardError {
    ShardError(format!("{what} {}: {e}", path.display()))
}

/// The file of shard `k` in `dir`.
pub fn shard_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("shard-{k:06}.parquet"))
}

/// One column of the file: name, type, nullable.
fn schema_columns(sweep: &Sweep) -> Vec<(String, ColumnType, bool)> {
    let mut cols = vec![("point".to_string(), ColumnType::Int, false)];
    cols.extend(
        sweep
            .axes
            .iter()
            .map(|a| (a.field.clone(), ColumnType::Float, false)),
    );
    cols.push(("status".into(), ColumnType::Text, false));
    cols.push(("message".into(), ColumnType::Text, true));
    cols.extend(
        sweep
            .analysis
            .columns()
            .into_iter()
            .map(|(n, t)| (n.to_string(), t, true)),
    );
    cols.push(("document".into(), ColumnType::Text, true));
    cols.push(("scene_hash".into(), ColumnType::Text, false));
    cols.push(("method".into(), ColumnType::Text, false));
    for k in ["rtol", "atol", "dt"] {
        cols.push((k.into(), ColumnType::Float, true));
    }
    cols.push(("crate_version".into(), ColumnType::Text, false));
    cols
}

fn schema(cols: &[(String, ColumnType, bool)]) -> parquet::errors::Result<Type> {
    let fields = cols
        .iter()
        .map(|(name, ty, nullable)| {
            let rep = if *nullable {
                Repetition::OPTIONAL
            } else {
                Repetition::REQUIRED
            };
            let b = match ty {
                ColumnType::Float => Type::primitive_type_builder(name, PhysicalType::DOUBLE),
                ColumnType::Int => Type::primitive_type_builder(name, PhysicalType::INT64),
                ColumnType::Text => Type::primitive_type_builder(name, PhysicalType::BYTE_ARRAY)
                    .with_logical_type(Some(LogicalType::String))
                    .with_converted_type(ConvertedType::UTF8),
            };
            b.with_repetition(rep).build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("vesicle_sweep")
        .with_fields(fields)
        .build()
}

/// The cells of one row in schema order.
fn row_cells(row: &Row, version: &str) -> Vec<Cell> {
    let mut cells = vec![Cell::Int(Some(row.point as i64))];
    cells.extend(row.coordinates.iter().map(|&x| Cell::Float(Some(x))));
    cells.push(Cell::Text(Some(row.status.to_string())));
    cells.push(Cell::Text(row.message.clone()));
    cells.extend(row.results.iter().cloned());
    cells.push(Cell::Text(row.document.clone()));
    cells.push(Cell::Text(Some(row.scene_hash.clone())));
    cells.push(Cell::Text(Some(row.method.clone())));
    cells.push(Cell::Float(row.rtol));
    cells.push(Cell::Float(row.atol));
    cells.push(Cell::Float(row.dt));
    cells.push(Cell::Text(Some(version.to_string())));
    cells
}

/// Values and definition levels of one column (a null is definition level 0).
fn column<T: Clone>(values: impl Iterator<Item = Option<T>>) -> (Vec<T>, Vec<i16>) {
    let mut out = Vec::new();
    let mut def = Vec::new();
    for v in values {
        match v {
            Some(x) => {
                out.push(x);
                def.push(1);
            }
            None => def.push(0),
        }
    }
    (out, def)
}

/// Encodes the rows of shard `k` as a Parquet file in memory.
pub fn encode(sweep: &Sweep, k: usize, rows: &[Row]) -> Result<Vec<u8>, ShardError> {
    let e = |err: parquet::errors::ParquetError| ShardError(format!("encoding shard {k}: {err}"));
    let cols = schema_columns(sweep);
    let schema = Arc::new(schema(&cols).map_err(e)?);
    let meta = vec![
        KeyValue::new(SPEC_HASH_KEY.to_string(), sweep.hash()),
        KeyValue::new("vesicle_sweep.shard".to_string(), k.to_string()),
        KeyValue::new(
            "vesicle_sweep.shards".to_string(),
            sweep.shards().to_string(),
        ),
    ];
    let props = Arc::new(
        WriterProperties::builder()
            .set_key_value_metadata(Some(meta))
            .build(),
    );
    let table: Vec<Vec<Cell>> = rows
        .iter()
        .map(|r| row_cells(r, &sweep.crate_version))
        .collect();
    let mut buf = Vec::new();
    let mut writer = SerializedFileWriter::new(&mut buf, schema, props).map_err(e)?;
    let mut group = writer.next_row_group().map_err(e)?;
    let mut j = 0;
    while let Some(mut col) = group.next_column().map_err(e)? {
        let nullable = cols[j].2;
        let cells = table.iter().map(|r| &r[j]);
        match cols[j].1 {
            ColumnType::Float => {
                let (v, d) = column(cells.map(|c| match c {
                    Cell::Float(x) => *x,
                    _ => None,
                }));
                let w = col.typed::<DoubleType>();
                w.write_batch(&v, nullable.then_some(&d[..]), None)
                    .map_err(e)?;
            }
            ColumnType::Int => {
                let (v, d) = column(cells.map(|c| match c {
                    Cell::Int(x) => *x,
                    _ => None,
                }));
                let w = col.typed::<Int64Type>();
                w.write_batch(&v, nullable.then_some(&d[..]), None)
                    .map_err(e)?;
            }
            ColumnType::Text => {
                let (v, d) = column(cells.map(|c| match c {
                    Cell::Text(x) => x.as_deref().map(ByteArray::from),
                    _ => None,
                }));
                let w = col.typed::<ByteArrayType>();
                w.write_batch(&v, nullable.then_some(&d[..]), None)
                    .map_err(e)?;
            }
        }
        col.close().map_err(e)?;
        j += 1;
    }
    group.close().map_err(e)?;
    writer.close().map_err(e)?;
    Ok(buf)
}

/// Writes `bytes` to `path` atomically ([`vesicle_harness::output::write_file`]: a unique
/// dot-named temporary file beside it, which dataset readers skip, fsynced and renamed over
/// `path`; removed on SIGINT/SIGTERM when the signal cleanup is installed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ShardError> {
    vesicle_harness::output::write_file(path, bytes).map_err(|e| ShardError(e.to_string()))
}

/// The folder of the shards' content digests (a leading underscore: dataset readers skip it).
pub const DIGESTS: &str = "_digests";

/// The digest file of shard `k` in `dir`: `HEX  shard-NNNNNN.parquet`, one line (the format
/// of `sha256sum`, so `cd DIR && cat _digests/* | sha256sum -c` checks the dataset).
pub fn digest_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(DIGESTS)
        .join(format!("shard-{k:06}.parquet.sha256"))
}

/// Writes shard `k` (its encoded `bytes`) into `dir`: the file atomically, then its content
/// digest. A shard without its digest (a crash between the two) is recomputed.
pub fn write_shard(dir: &Path, k: usize, bytes: &[u8]) -> Result<(), ShardError> {
    let digests = dir.join(DIGESTS);
    std::fs::create_dir_all(&digests).map_err(|e| fail("cannot create", &digests, e))?;
    write_atomic(&shard_path(dir, k), bytes)?;
    let line = format!(
        "{}  shard-{k:06}.parquet\n",
        crate::digest::sha256_hex(bytes)
    );
    write_atomic(&digest_path(dir, k), line.as_bytes())
}

/// The value of key `key` in a shard file's metadata.
fn meta_value(reader: &SerializedFileReader<File>, key: &str) -> Option<String> {
    reader
        .metadata()
        .file_metadata()
        .key_value_metadata()?
        .iter()
        .find(|kv| kv.key == key)
        .and_then(|kv| kv.value.clone())
}

/// The spec hash in a shard file's metadata, or None when the file is missing or is not a
/// readable shard (then it is recomputed).
pub fn shard_hash(path: &Path) -> Option<String> {
    let file = File::open(path).ok()?;
    let reader = SerializedFileReader::new(file).ok()?;
    meta_value(&reader, SPEC_HASH_KEY)
}

/// Checks that shard `k` in `dir` is a shard of the sweep with hash `spec_hash` holding
/// exactly the points `points`, unchanged since it was written: its bytes match the recorded
/// digest, its metadata carries the hash and the index `k`, and its `point` column is
/// `points` in order. The error says what is wrong (for `sweep plot`; a run recomputes it).
pub fn verify_shard(
    dir: &Path,
    k: usize,
    spec_hash: &str,
    points: std::ops::Range<usize>,
) -> Result<(), String> {
    let path = shard_path(dir, k);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err("missing".into()),
        Err(e) => return Err(format!("cannot read it: {e}")),
    };
    let recorded = std::fs::read_to_string(digest_path(dir, k))
        .map_err(|_| format!("no recorded digest ({DIGESTS}/ holds none for it)"))?;
    let recorded = recorded.split_whitespace().next().unwrap_or_default();
    if recorded != crate::digest::sha256_hex(&bytes) {
        return Err("its content does not match the digest recorded when it was written (changed or damaged since)".into());
    }
    let file = File::open(&path).map_err(|e| format!("cannot open it: {e}"))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| format!("not a readable shard: {e}"))?;
    let hash = meta_value(&reader, SPEC_HASH_KEY);
    if hash.as_deref() != Some(spec_hash) {
        return Err(format!(
            "a shard of another sweep (spec hash {}; this one is {spec_hash})",
            hash.as_deref().unwrap_or("none")
        ));
    }
    let index = meta_value(&reader, "vesicle_sweep.shard");
    if index.as_deref() != Some(k.to_string().as_str()) {
        return Err(format!(
            "shard {} of the sweep, not shard {k}",
            index.as_deref().unwrap_or("(unnumbered)")
        ));
    }
    let schema = reader.metadata().file_metadata().schema();
    let point = schema
        .get_fields()
        .iter()
        .find(|f| f.name() == "point")
        .cloned()
        .ok_or("no `point` column")?;
    let projection = Type::group_type_builder(schema.name())
        .with_fields(vec![point])
        .build()
        .map_err(|e| e.to_string())?;
    let rows = reader
        .get_row_iter(Some(projection))
        .map_err(|e| format!("cannot read its points: {e}"))?;
    let mut got = Vec::new();
    for row in rows {
        let row = row.map_err(|e| format!("cannot read its points: {e}"))?;
        match row.get_column_iter().next() {
            Some((_, Field::Long(i))) => got.push(*i),
            _ => return Err("a `point` that is not an integer".into()),
        }
    }
    let want: Vec<i64> = points.clone().map(|i| i as i64).collect();
    if got != want {
        let span = match (got.first(), got.last()) {
            (Some(a), Some(b)) => format!("{} points from {a} to {b}", got.len()),
            _ => "no points".into(),
        };
        return Err(format!(
            "holds {span}, not the points {} to {}",
            points.start,
            points.end.saturating_sub(1)
        ));
    }
    Ok(())
}

/// Whether shard `k` of `sweep` is already in `dir`, verified ([`verify_shard`]: its digest,
/// spec hash, index and points): a finished shard is never recomputed, and one that fails the
/// check is.
pub fn is_done(sweep: &Sweep, dir: &Path, k: usize) -> bool {
    verify_shard(dir, k, &sweep.hash(), sweep.shard_points(k)).is_ok()
}

/// The rows of a shard file as JSON objects (column name -> value), for plots and checks.
pub fn read_rows(
    path: &Path,
) -> Result<Vec<serde_json::Map<String, serde_json::Value>>, ShardError> {
    let file = File::open(path).map_err(|e| fail("cannot open", path, e))?;
    let reader = SerializedFileReader::new(file).map_err(|e| fail("cannot read", path, e))?;
    let rows = reader
        .get_row_iter(None)
        .map_err(|e| fail("cannot read", path, e))?;
    let mut out = Vec::new();
    for row in rows {
        let row = row.map_err(|e| fail("cannot read a row of", path, e))?;
        let mut map = serde_json::Map::new();
        for (name, field) in row.get_column_iter() {
            let value = match field {
                Field::Long(i) => serde_json::Value::from(*i),
                Field::Double(x) => serde_json::Value::from(*x),
                Field::Str(s) => serde_json::Value::from(s.as_str()),
                _ => serde_json::Value::Null,
            };
            map.insert(name.clone(), value);
        }
        out.push(map);
    }
    Ok(out)
}
