// The final packing of a point: reads the extended XYZ of `tapsim packing`
// (README.md) and draws it on a <canvas>: disks in the x-z plane, or spheres
// projected on x-z, each arch in a colour of its own with its supports.
(function (T) {
  'use strict';

  // Reads the extended XYZ of `tapsim packing` (README.md): the column layout
  // comes from its Properties, the container from its Lattice.
  function parseXyz(text) {
    const lines = text.split('\n');
    const n = parseInt(lines[0], 10);
    if (!(n >= 0)) throw new Error('not an extended XYZ file (no particle count)');
    const meta = {};
    for (const m of (lines[1] || '').matchAll(/([A-Za-z_][\w-]*)=("([^"]*)"|\S+)/g)) {
      meta[m[1]] = m[3] !== undefined ? m[3] : m[2];
    }
    const cols = {};
    let at = 0;
    const props = (meta.Properties || 'species:S:1:pos:R:3:radius:R:1').split(':');
    for (let i = 0; i + 2 < props.length; i += 3) {
      cols[props[i]] = at;
      at += parseInt(props[i + 2], 10);
    }
    const lattice = (meta.Lattice || '').trim().split(/\s+/).map(Number);
    const particles = [];
    for (let i = 0; i < n; i++) {
      const f = (lines[i + 2] || '').trim().split(/\s+/);
      if (f.length < 5) break;
      const p = cols.pos !== undefined ? cols.pos : 1;
      particles.push({
        x: Number(f[p]), y: Number(f[p + 1]), z: Number(f[p + 2]),
        r: cols.radius !== undefined ? Number(f[cols.radius]) : 0.5,
        arch: cols.arch !== undefined ? parseInt(f[cols.arch], 10) : -1,
        // Support ids: a particle's 0-based index, or < 0 (none, floor, walls).
        supports: ['support1', 'support2', 'support3'].filter((c) => cols[c] !== undefined)
          .map((c) => parseInt(f[cols[c]], 10)),
      });
    }
    const width = lattice.length === 9 ? lattice[0] : Math.max(...particles.map((q) => q.x + q.r));
    const depth = lattice.length === 9 ? lattice[4] : 1;
    const threeD = particles.some((q) => q.y !== 0) || depth > 1;
    const periodicX = /^\s*T/i.test(meta.pbc || '');
    return { meta, particles, width, depth, threeD, periodicX, hasArches: cols.arch !== undefined };
  }

  function archColor(id) {
    const hue = (id * 137.508) % 360;
    return `hsl(${hue.toFixed(1)}, 70%, ${id % 2 ? 42 : 52}%)`;
  }

  // Disks in the x-z plane (2D) or spheres projected on x-z (3D, far ones
  // first), each arch in its own colour, the others grey.
  function drawPacking(container, bed) {
    const canvas = container.querySelector('canvas');
    const ps = bed.particles;
    const zTop = Math.max(1, ...ps.map((q) => q.z + q.r));
    const xMin = Math.min(0, ...ps.map((q) => q.x - q.r));
    const xMax = Math.max(bed.width, ...ps.map((q) => q.x + q.r));
    const cssW = Math.max(200, container.clientWidth || 500);
    const margin = 6;
    let scale = (cssW - 2 * margin) / (xMax - xMin);
    scale = Math.min(scale, 560 / zTop);
    const cssH = Math.ceil(zTop * scale + 2 * margin);
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(cssW * dpr);
    canvas.height = Math.round(cssH * dpr);
    canvas.style.width = `${cssW}px`;
    canvas.style.height = `${cssH}px`;
    const ctx = canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, cssW, cssH);
    const X = (x) => margin + (x - xMin) * scale;
    const Z = (z) => cssH - margin - z * scale;
    // The floor, and the side walls (dashed where the bed is periodic in x).
    ctx.strokeStyle = '#6b7480';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(X(0), Z(0)); ctx.lineTo(X(bed.width), Z(0));
    ctx.stroke();
    ctx.setLineDash(bed.periodicX ? [4, 4] : []);
    ctx.beginPath();
    ctx.moveTo(X(0), Z(0)); ctx.lineTo(X(0), Z(zTop));
    ctx.moveTo(X(bed.width), Z(0)); ctx.lineTo(X(bed.width), Z(zTop));
    ctx.stroke();
    ctx.setLineDash([]);
    const order = ps.map((_, i) => i);
    if (bed.threeD) order.sort((a, b) => ps[b].y - ps[a].y);
    const arches = new Set();
    for (const i of order) {
      const q = ps[i];
      const inArch = q.arch >= 0;
      if (inArch) arches.add(q.arch);
      const cx = X(q.x), cz = Z(q.z), r = Math.max(0.5, q.r * scale);
      const fill = inArch ? archColor(q.arch) : '#d5dbe3';
      ctx.beginPath();
      ctx.arc(cx, cz, r, 0, 2 * Math.PI);
      if (bed.threeD) {
        const g = ctx.createRadialGradient(cx - r / 3, cz - r / 3, r / 8, cx, cz, r);
        g.addColorStop(0, '#ffffff');
        g.addColorStop(1, fill);
        ctx.fillStyle = g;
      } else {
        ctx.fillStyle = fill;
      }
      ctx.fill();
      ctx.strokeStyle = inArch ? 'rgba(0,0,0,0.55)' : '#9aa4b0';
      ctx.lineWidth = 0.8;
      ctx.stroke();
    }
    // Within each arch, a line from every particle to its particle supports.
    ctx.strokeStyle = 'rgba(20,24,32,0.75)';
    ctx.lineWidth = 1.2;
    ctx.beginPath();
    for (const q of ps) {
      if (q.arch < 0) continue;
      for (const s of q.supports) {
        if (s < 0 || s >= ps.length || ps[s].arch !== q.arch) continue;
        ctx.moveTo(X(q.x), Z(q.z));
        ctx.lineTo(X(ps[s].x), Z(ps[s].z));
      }
    }
    ctx.stroke();
    container.dataset.particles = String(ps.length);
    container.dataset.arches = String(arches.size);
    return arches.size;
  }

  Object.assign(T, { parseXyz, drawPacking });
})(window.tapsim = window.tapsim || {});
