# Usage: python3 bench/rms_coarsened.py FACTOR FILE.h5... (needs h5dump). Prints the RMS of the solid
# fraction in the developed region (t >= 3 s, 0.5 <= z <= 2 m) after FACTOR x FACTOR block means,
# to compare grids on the same cells (docs/ACCURACY.md §5). FACTOR = 1 reproduces the analysis layer.
# RMS of solid-fraction fluctuation in the developed region (t >= 3 s, 0.5 <= z_centre <= 2 m),
# on the native grid and coarsened by factor f (block means), from h5dump text output.
import subprocess, sys, re, math
def ds(path, name):
    out = subprocess.run(["h5dump", "-y", "-w", "0", "-d", name, path], capture_output=True, text=True).stdout
    body = out[out.index("DATA {")+6: out.rindex("}")]
    return [float(x) for x in re.split(r"[,\s]+", body.replace("}", " ")) if x]
def rms(path, f):
    t = ds(path, "/fields/time")
    c = ds(path, "/fields/solid_fraction")
    nt = len(t); n = len(c) // nt
    # dims: [time, z, y]; get ny from attribute
    a = subprocess.run(["h5dump", "-A", "-a", "/fields/ny", path], capture_output=True, text=True).stdout
    ny = int(re.search(r"\(0\): (\d+)", a).group(1)); nz = n // ny
    dz = 2.0 / nz
    vals = []
    for it in range(nt):
        if t[it] < 3.0 - 1e-9: continue
        fr = c[it*n:(it+1)*n]
        for K in range(nz // f):
            zc = (K + 0.5) * f * dz
            if zc < 0.5 or zc > 2.0: continue
            for J in range(ny // f):
                s = 0.0
                for kk in range(f):
                    for jj in range(f):
                        s += fr[(K*f+kk)*ny + J*f+jj]
                vals.append(s / (f*f))
    m = sum(vals)/len(vals)
    return math.sqrt(sum((v-m)**2 for v in vals)/len(vals)), m
for p in sys.argv[2:]:
    f = int(sys.argv[1])
    r, m = rms(p, f)
    print("%s f=%d rms=%.5f mean=%.5f" % (p.split('/')[-1], f, r, m))
