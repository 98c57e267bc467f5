#!/usr/bin/env bash
# Writes the DEM fixtures of the terrain reader's tests with GDAL itself (gdal_translate,
# GDAL 3.6), so that the reader is tested on files as GDAL writes them. The heights are
# synthetic: planes, whose bilinear interpolation is exact, so the tests know every height.
# Needs python3 and gdal-bin; the outputs are committed, so the tests need neither.
set -euo pipefail
cd "$(dirname "$0")"
python3 - <<'PY'
# geographic: z = 200 + 3000·(lon + 4.5) + 2000·(lat − 56.5), 0.01° pixels, one void at
# column 5, row 3
ncols, nrows, x0, y0, cs = 60, 40, -4.5, 56.5, 0.01
with open("geo.asc", "w") as f:
    f.write(f"ncols {ncols}\nnrows {nrows}\nxllcorner {x0}\nyllcorner {y0}\ncellsize {cs}\nNODATA_value -9999\n")
    for r in range(nrows):
        lat = y0 + (nrows - r - 0.5) * cs
        vals = []
        for c in range(ncols):
            lon = x0 + (c + 0.5) * cs
            z = 200 + 3000 * (lon + 4.5) + 2000 * (lat - 56.5)
            vals.append("-9999" if (r, c) == (3, 5) else f"{z:.4f}")
        f.write(" ".join(vals) + "\n")
# UTM 30N: z = 150 + 0.004·(E − 430000) + 0.006·(N − 6300000), 100 m pixels
ncols, nrows, x0, y0, cs = 50, 40, 430000.0, 6300000.0, 100.0
with open("utm.asc", "w") as f:
    f.write(f"ncols {ncols}\nnrows {nrows}\nxllcorner {x0}\nyllcorner {y0}\ncellsize {cs}\nNODATA_value -32768\n")
    for r in range(nrows):
        n = y0 + (nrows - r - 0.5) * cs
        f.write(" ".join(f"{150 + 0.004 * (x0 + (c + 0.5) * cs - 430000) + 0.006 * (n - 6300000):.4f}" for c in range(ncols)) + "\n")
PY
gdal_translate -q -a_srs EPSG:4326 -ot Float32 -co COMPRESS=DEFLATE -co PREDICTOR=3 -co TILED=YES \
    -co BLOCKXSIZE=16 -co BLOCKYSIZE=16 geo.asc geo_f32_deflate_pred3_tiled.tif
gdal_translate -q -a_srs EPSG:4326 -ot Int16 -co COMPRESS=LZW -co PREDICTOR=2 geo.asc geo_i16_lzw.tif
gdal_translate -q -a_srs EPSG:32630 -ot Float32 -co COMPRESS=DEFLATE -co PREDICTOR=3 utm.asc utm30n_f32.tif
gdal_translate -q -a_srs EPSG:32630 -ot Int16 utm.asc utm30n_i16.tif
rm -f geo.asc utm.asc ./*.aux.xml
