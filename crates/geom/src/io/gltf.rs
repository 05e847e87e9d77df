//! Binary glTF 2.0 (`.glb`) export of point clouds and triangle meshes, so results open in
//! Blender or any web viewer.
//!
//! Written by hand with `serde_json`: the `gltf` crate is oriented to reading (its writer side,
//! `gltf-json`, is only the JSON schema) and would pull in image decoders for a 100-line job.
//!
//! Layout (glTF 2.0 §4.4, "GLB File Format Specification"): a 12-byte header `magic "glTF",
//! version 2, total length`, then a JSON chunk padded with spaces and a BIN chunk padded with
//! zeros, each `length, type` then payload, every length a multiple of 4. One scene, one node,
//! one mesh, one primitive:
//!
//! - `POSITION`: `FLOAT VEC3`, `count = n`, with `min`/`max` (required by the spec). glTF has no
//!   `f64` positions, so they are stored relative to the centre `c` of the bounding box,
//!   `f32(p − c)`, and the node carries `translation = c`: metre-scale scans with large
//!   georeferenced offsets keep sub-millimetre precision.
//! - `COLOR_0` (clouds with `red`, `green`, `blue` properties of type `u8` or `u16`):
//!   `UNSIGNED_BYTE VEC4` normalised, alpha 255 (four bytes keep every element 4-aligned).
//! - Meshes: `indices` as `UNSIGNED_INT SCALAR`, mode `TRIANGLES` (4); clouds: mode `POINTS` (0).

use std::path::Path;

use serde_json::{Value, json};

use crate::Vec3;
use crate::cloud::{PointCloud, PropertyValues};
use crate::error::GeomError;
use crate::io::atomic::write_atomic;
use crate::mesh::TriMesh;

/// `"glTF"` as a little-endian `u32`.
const MAGIC: u32 = 0x4654_6C67;
/// Chunk type of the JSON chunk (`"JSON"`).
const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk (`"BIN\0"`).
const CHUNK_BIN: u32 = 0x004E_4942;
/// Accessor component types.
const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_INT: u32 = 5125;
/// Buffer view targets.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Writes `cloud` as a `.glb` point cloud (mode `POINTS`, `COLOR_0` when it has colours),
/// atomically.
///
/// # Errors
/// The cloud's [`PointCloud::validate`] errors; [`GeomError::Degenerate`] beyond `u32::MAX`
/// points; [`GeomError::Io`] when the file cannot be written.
pub fn write_glb_cloud(path: &Path, cloud: &PointCloud) -> Result<(), GeomError> {
    write_glb(path, cloud, &[])
}

/// Writes `mesh` as a `.glb` indexed triangle mesh (mode `TRIANGLES`), atomically.
///
/// # Errors
/// The mesh's [`TriMesh::validate`] errors; [`GeomError::Degenerate`] beyond `u32::MAX`
/// vertices; [`GeomError::Io`] when the file cannot be written.
pub fn write_glb_mesh(path: &Path, mesh: &TriMesh) -> Result<(), GeomError> {
    let what = path.display().to_string();
    mesh.validate(&what)?;
    let bytes = encode(&mesh.vertices, None, Some(&mesh.triangles), &what)?;
    write_atomic(path, |w| w.write_all(&bytes))
}

/// Writes `cloud` (with `COLOR_0` when it has colours) as a `.glb` point cloud, or as a mesh over
/// `triangles` when there are any, atomically.
///
/// # Errors
/// As [`write_glb_cloud`], and triangle indices out of range.
pub fn write_glb(path: &Path, cloud: &PointCloud, triangles: &[[u32; 3]]) -> Result<(), GeomError> {
    let what = path.display().to_string();
    super::validate(cloud, triangles, &what)?;
    let colours = colours(cloud);
    let triangles = (!triangles.is_empty()).then_some(triangles);
    let bytes = encode(&cloud.positions, colours.as_deref(), triangles, &what)?;
    write_atomic(path, |w| w.write_all(&bytes))
}

/// RGBA bytes from the cloud's `red`, `green`, `blue` properties (`u8`, or `u16` scaled by
/// 1/257), or `None` when it has no such colours.
fn colours(cloud: &PointCloud) -> Option<Vec<[u8; 4]>> {
    let channel = |name: &str| -> Option<Vec<u8>> {
        match &cloud.property(name)?.values {
            PropertyValues::U8(v) => Some(v.clone()),
            PropertyValues::U16(v) => Some(v.iter().map(|&c| (c / 257) as u8).collect()),
            _ => None,
        }
    };
    let (r, g, b) = (channel("red")?, channel("green")?, channel("blue")?);
    Some((0..cloud.len()).map(|i| [r[i], g[i], b[i], 255]).collect())
}

/// Appends `bytes` to `bin` at a 4-aligned offset and returns the buffer view describing them.
fn push_view(bin: &mut Vec<u8>, bytes: &[u8], target: u32) -> Value {
    bin.resize(bin.len().next_multiple_of(4), 0);
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target })
}

/// The whole `.glb` file: positions (+ colours) and, for a mesh, triangle indices.
fn encode(
    positions: &[Vec3],
    colours: Option<&[[u8; 4]]>,
    triangles: Option<&[[u32; 3]]>,
    what: &str,
) -> Result<Vec<u8>, GeomError> {
    if u32::try_from(positions.len()).is_err() {
        return Err(GeomError::Degenerate {
            what: what.into(),
            message: format!(
                "{} points exceed glTF's u32 counts; decimate first",
                positions.len()
            ),
        });
    }
    let (lo, hi) = crate::cloud::bounds_of(positions).ok_or_else(|| GeomError::Degenerate {
        what: what.into(),
        message: "nothing to write".into(),
    })?;
    let centre = 0.5 * (lo + hi);
    let local: Vec<[f32; 3]> = positions
        .iter()
        .map(|p| [0, 1, 2].map(|k| (p[k] - centre[k]) as f32))
        .collect();
    let (mut min, mut max) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for q in &local {
        for k in 0..3 {
            min[k] = min[k].min(q[k]);
            max[k] = max[k].max(q[k]);
        }
    }
    let mut bin = Vec::new();
    let pos_bytes: Vec<u8> = local
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let mut views = vec![push_view(&mut bin, &pos_bytes, ARRAY_BUFFER)];
    let n = positions.len();
    let mut accessors = vec![json!({
        "bufferView": 0, "componentType": FLOAT, "count": n, "type": "VEC3",
        "min": min, "max": max,
    })];
    let mut attributes = json!({ "POSITION": 0 });
    if let Some(c) = colours {
        views.push(push_view(&mut bin, c.as_flattened(), ARRAY_BUFFER));
        attributes["COLOR_0"] = json!(accessors.len());
        accessors.push(json!({
            "bufferView": views.len() - 1, "componentType": UNSIGNED_BYTE, "normalized": true,
            "count": n, "type": "VEC4",
        }));
    }
    let mut primitive = json!({ "attributes": attributes, "mode": 0 });
    if let Some(tris) = triangles {
        let flat = tris.as_flattened();
        let idx: Vec<u8> = flat.iter().flat_map(|i| i.to_le_bytes()).collect();
        views.push(push_view(&mut bin, &idx, ELEMENT_ARRAY_BUFFER));
        primitive["indices"] = json!(accessors.len());
        primitive["mode"] = json!(4);
        accessors.push(json!({
            "bufferView": views.len() - 1, "componentType": UNSIGNED_INT, "count": flat.len(),
            "type": "SCALAR",
            "min": [flat.iter().min().copied().unwrap_or(0)],
            "max": [flat.iter().max().copied().unwrap_or(0)],
        }));
    }
    bin.resize(bin.len().next_multiple_of(4), 0);
    let doc = json!({
        "asset": { "version": "2.0", "generator": concat!("ffdkit ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "translation": [centre.x, centre.y, centre.z] }],
        "meshes": [{ "primitives": [primitive] }],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": views,
        "accessors": accessors,
    });
    let mut text = serde_json::to_vec(&doc).expect("a JSON value serialises");
    text.resize(text.len().next_multiple_of(4), b' ');
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let total32 = u32::try_from(total).map_err(|_| GeomError::Degenerate {
        what: what.into(),
        message: format!("{total} bytes exceed the 4 GiB a .glb can hold; decimate first"),
    })?;
    let mut out = Vec::with_capacity(total);
    for word in [MAGIC, 2, total32, text.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&text);
    for word in [bin.len() as u32, CHUNK_BIN] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&bin);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::Property;

    /// A parsed `.glb`: the JSON document and the BIN chunk, after checking the container.
    fn parse(bytes: &[u8]) -> (Value, Vec<u8>) {
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(&bytes[0..4], b"glTF");
        assert_eq!(word(4), 2, "version");
        assert_eq!(word(8), bytes.len(), "header length");
        let json_len = word(12);
        assert_eq!(json_len % 4, 0);
        assert_eq!(&bytes[16..20], b"JSON");
        let doc: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
        let at = 20 + json_len;
        let bin_len = word(at);
        assert_eq!(bin_len % 4, 0);
        assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
        assert_eq!(at + 8 + bin_len, bytes.len(), "chunks fill the file");
        assert_eq!(doc["buffers"][0]["byteLength"], bin_len);
        assert_eq!(doc["asset"]["version"], "2.0");
        (doc, bytes[at + 8..].to_vec())
    }

    /// The bytes of accessor `a`, checking its view's offset alignment and byte length.
    fn accessor_bytes<'a>(doc: &Value, bin: &'a [u8], a: usize, elem: usize) -> &'a [u8] {
        let acc = &doc["accessors"][a];
        let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap() as usize;
        let len = view["byteLength"].as_u64().unwrap() as usize;
        assert_eq!(off % 4, 0, "accessor {a} misaligned");
        assert_eq!(len, acc["count"].as_u64().unwrap() as usize * elem);
        &bin[off..off + len]
    }

    fn decode_positions(doc: &Value, bin: &[u8]) -> Vec<Vec3> {
        let t: Vec<f64> = serde_json::from_value(doc["nodes"][0]["translation"].clone()).unwrap();
        let bytes = accessor_bytes(doc, bin, 0, 12);
        bytes
            .chunks(12)
            .map(|c| {
                let f = |k: usize| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
                Vec3::new(f(0) as f64 + t[0], f(1) as f64 + t[1], f(2) as f64 + t[2])
            })
            .collect()
    }

    #[test]
    fn cloud_round_trips_positions_and_colours() {
        // Offsets like a georeferenced scan; every coordinate and the box centre are exact in
        // f32 steps of 1/64 around it, so decoding must give the input back exactly.
        let base = Vec3::new(500_000.0, 4_000_000.0, 100.0);
        let positions: Vec<Vec3> = (0..7)
            .map(|i| base + Vec3::new(i as f64 / 64.0, -(i as f64) / 32.0, (i % 3) as f64))
            .collect();
        let mut cloud = PointCloud::from_positions(positions.clone());
        for (name, k) in [("red", 0u8), ("green", 1), ("blue", 2)] {
            cloud.properties.push(Property {
                name: name.into(),
                values: PropertyValues::U8((0..7).map(|i| i * 30 + k).collect()),
            });
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.glb");
        write_glb_cloud(&path, &cloud).unwrap();
        let (doc, bin) = parse(&std::fs::read(&path).unwrap());
        let prim = &doc["meshes"][0]["primitives"][0];
        assert_eq!(prim["mode"], 0);
        assert!(prim.get("indices").is_none());
        assert_eq!(doc["accessors"][0]["count"], 7);
        assert_eq!(decode_positions(&doc, &bin), positions);
        // min/max are the stored values' bounds.
        let mins: Vec<f64> = serde_json::from_value(doc["accessors"][0]["min"].clone()).unwrap();
        assert_eq!(mins, vec![-3.0 / 64.0, -3.0 / 32.0, -1.0]);
        let c = prim["attributes"]["COLOR_0"].as_u64().unwrap() as usize;
        assert_eq!(doc["accessors"][c]["normalized"], true);
        let rgba = accessor_bytes(&doc, &bin, c, 4);
        assert_eq!(&rgba[4..8], &[30, 31, 32, 255]);
    }

    #[test]
    fn mesh_round_trips_indices() {
        // The cube's vertices rounded to f32 (its box is centred on 0): decoding is exact.
        let mut mesh = crate::primitives::Primitive::Cube.mesh(4).unwrap();
        for v in &mut mesh.vertices {
            *v = v.map(|c| c as f32 as f64);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.glb");
        write_glb_mesh(&path, &mesh).unwrap();
        let (doc, bin) = parse(&std::fs::read(&path).unwrap());
        let prim = &doc["meshes"][0]["primitives"][0];
        assert_eq!(prim["mode"], 4);
        assert!(prim["attributes"].get("COLOR_0").is_none());
        assert_eq!(decode_positions(&doc, &bin), mesh.vertices);
        let i = prim["indices"].as_u64().unwrap() as usize;
        assert_eq!(doc["accessors"][i]["count"], 3 * mesh.triangles.len());
        let idx: Vec<u32> = accessor_bytes(&doc, &bin, i, 4)
            .chunks(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(idx, mesh.triangles.as_flattened());
        assert_eq!(doc["accessors"][i]["max"][0], mesh.vertices.len() - 1);
    }

    #[test]
    fn bad_input_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.glb");
        let nan = PointCloud::from_positions(vec![Vec3::new(f64::NAN, 0.0, 0.0)]);
        assert!(write_glb_cloud(&path, &nan).is_err());
        assert!(write_glb_mesh(&path, &TriMesh::default()).is_err());
        assert!(!path.exists());
    }
}
