#!/usr/bin/env python3
"""LAS/LAZ fixtures for ffdkit-geom's LAS reader and writer, written by laspy + lazrs (an
independent LAS implementation).

Writes crates/geom/tests/fixtures/las/pf{0..10}.las (LAS 1.2 for formats 0-3, 1.3 for 4-5, 1.4 for 6-10)
and pf{0..3,6..8}.laz (LASzip through lazrs), each with N points whose every standard field holds
seeded random values over its whole range, three extra-bytes dimensions (uint8 `flag`, int32
`range_mm` with scale 0.001 / offset 10, float64 `temperature`), a coordinate system record
(GeoTIFF keys for 1.2, OGC WKT for 1.4), one EVLR for 1.4, a system identifier and a creation
date; and pf{K}.json with the header's scales and offsets and the values laspy reads back (the
raw integers for every field and extra byte), which crates/geom/tests/io_las.rs compares with ffdkit's reading.

Also writes fuzz_seed.laz (point format 3, 64 points, no extra bytes): the seed file of the LAZ
mutation corpus in crates/geom/tests/io_laz_fuzz.rs.

Usage (from the repository root):
    pip install laspy lazrs numpy
    python3 scripts/las_fixtures.py
"""

import datetime
import json
import pathlib

import laspy
import numpy as np

N = 20
OUT = pathlib.Path("crates/geom/tests/fixtures/las")
WKT = (
    'PROJCS["WGS 84 / UTM zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,'
    '298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],'
    'PROJECTION["Transverse_Mercator"],PARAMETER["central_meridian",9],UNIT["metre",1]]'
)


def fill(las, rng, fmt):
    n = N
    las.X = rng.integers(-2**31, 2**31 - 1, n, dtype=np.int64).astype(np.int32)
    las.Y = rng.integers(-2**31, 2**31 - 1, n, dtype=np.int64).astype(np.int32)
    las.Z = rng.integers(-2**31, 2**31 - 1, n, dtype=np.int64).astype(np.int32)
    las.intensity = rng.integers(0, 65536, n)
    extended = fmt >= 6
    ret_max = 16 if extended else 6  # LAS < 1.4 counts returns 1-5 only
    las.return_number = rng.integers(0, ret_max, n)
    las.number_of_returns = rng.integers(0, ret_max, n)
    las.scan_direction_flag = rng.integers(0, 2, n)
    las.edge_of_flight_line = rng.integers(0, 2, n)
    las.classification = rng.integers(0, 256 if extended else 32, n)
    las.synthetic = rng.integers(0, 2, n)
    las.key_point = rng.integers(0, 2, n)
    las.withheld = rng.integers(0, 2, n)
    las.user_data = rng.integers(0, 256, n)
    las.point_source_id = rng.integers(0, 65536, n)
    if extended:
        las.overlap = rng.integers(0, 2, n)
        las.scanner_channel = rng.integers(0, 4, n)
        las.scan_angle = rng.integers(-30000, 30001, n)
    else:
        las.scan_angle_rank = rng.integers(-90, 91, n)
    dims = set(las.point_format.dimension_names)
    if "gps_time" in dims:
        las.gps_time = rng.uniform(0, 1e9, n)
    if "red" in dims:
        for c in ("red", "green", "blue"):
            las[c] = rng.integers(0, 65536, n)
    if "nir" in dims:
        las.nir = rng.integers(1, 65536, n)
    if "wavepacket_index" in dims:
        las.wavepacket_index = rng.integers(0, 256, n)
        las.wavepacket_offset = rng.integers(0, 2**40, n)
        las.wavepacket_size = rng.integers(0, 2**32, n)
        las.return_point_wave_location = rng.uniform(-1e3, 1e3, n).astype(np.float32)
        for c in ("x_t", "y_t", "z_t"):
            las[c] = rng.uniform(-1, 1, n).astype(np.float32)
    las.flag = rng.integers(0, 256, n)
    las.range_mm = rng.uniform(-1e6, 1e6, n)
    las.temperature = rng.uniform(-40, 60, n)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for fmt in range(11):
        rng = np.random.default_rng(1000 + fmt)
        version = "1.4" if fmt >= 6 else ("1.3" if fmt >= 4 else "1.2")
        header = laspy.LasHeader(point_format=fmt, version=version)
        header.scales = np.array([0.001, 0.01, 0.0001])
        header.offsets = np.array([512000.0, 4100000.0, -20.0])
        header.system_identifier = "ffdkit fixture (laspy)"
        header.generating_software = "laspy " + laspy.__version__
        header.creation_date = datetime.date(2024, 3, 17)
        header.add_extra_dims(
            [
                laspy.ExtraBytesParams("flag", "u1", description="a byte"),
                laspy.ExtraBytesParams(
                    "range_mm", "i4", scales=np.array([0.001]), offsets=np.array([10.0])
                ),
                laspy.ExtraBytesParams("temperature", "f8", description="deg C"),
            ]
        )
        if fmt >= 6:
            header.vlrs.append(laspy.vlrs.known.WktCoordinateSystemVlr(WKT))
        else:
            keys = laspy.vlrs.known.GeoKeyDirectoryVlr()
            keys.parse_record_data(
                np.array([1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32632], dtype=np.uint16).tobytes()
            )
            header.vlrs.append(keys)
        las = laspy.LasData(header)
        fill(las, rng, fmt)
        if fmt >= 6:
            las.evlrs = laspy.vlrs.vlrlist.VLRList()
            las.evlrs.append(laspy.VLR("ffdkit", 7, "an EVLR", b"large record payload" * 3))
        las.write(OUT / f"pf{fmt}.las")
        if fmt not in (4, 5, 9, 10):
            las.write(OUT / f"pf{fmt}.laz", laz_backend=laspy.LazBackend.Lazrs)
        back = laspy.read(OUT / f"pf{fmt}.las")
        record = {"scales": back.header.scales.tolist(), "offsets": back.header.offsets.tolist()}
        for name in back.point_format.dimension_names:
            values = np.asarray(back.points.array[name] if name in back.points.array.dtype.names else back[name])
            record[name] = values.tolist()
        with open(OUT / f"pf{fmt}.json", "w") as f:
            json.dump(record, f)

    rng = np.random.default_rng(7)
    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales = np.array([0.01, 0.01, 0.01])
    las = laspy.LasData(header)
    n = 64
    t = np.arange(n)
    las.x = np.cos(t / 5.0) * 3
    las.y = np.sin(t / 5.0) * 3
    las.z = t / 10.0
    las.intensity = rng.integers(0, 65536, n)
    las.gps_time = t * 0.5
    las.red = rng.integers(0, 65536, n)
    las.write(OUT / "fuzz_seed.laz", laz_backend=laspy.LazBackend.Lazrs)


if __name__ == "__main__":
    main()
