// ffdkit report viewer: a small WebGL 1 viewer for points and triangles, orbit (drag), zoom
// (wheel), state buttons (before / after). Written by hand rather than bundling three.js:
// three.js would be ~600 kB of vendored JavaScript in every report (or an npm step in every
// build), for the one thing we need: coloured points and flat-shaded triangles.
//
// Data: <script type="application/json" id="ffdkit-viewer-data"> holds
// {states: [{name, objects: [{name, colour: [r, g, b], positions: base64 f32 LE xyz,
//  triangles: base64 u32 LE (empty for points)}]}]}, positions centred on the scene's box.
// Objects whose name starts with "pairs" are line segments (positions two by two: the pair
// layer, one object per distance class) and are listed in the legend with their colour.
// After every draw the canvas's dataset gets `drawn` (vertices drawn), `pairs` (pair segments
// drawn) and `rect` (x,y,w,h in page pixels); failures go to console.error and the page, so the headless browser check
// (scripts/browser_check.sh) sees them.
(function () {
  "use strict";
  const canvas = document.getElementById("ffdkit-viewer");
  const source = document.getElementById("ffdkit-viewer-data");
  const status = document.getElementById("ffdkit-viewer-status");
  if (!canvas || !source) return;

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  // Column-major 4x4 matrices.
  function multiply(a, b) {
    const out = new Float32Array(16);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        out[c * 4 + r] = s;
      }
    return out;
  }
  function rotationX(t) {
    const c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 0, 0, 1]);
  }
  function rotationZ(t) {
    const c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([c, s, 0, 0, -s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
  }
  function ortho(halfW, halfH, depth) {
    return new Float32Array([1 / halfW, 0, 0, 0, 0, 1 / halfH, 0, 0, 0, 0, -1 / depth, 0, 0, 0, 0, 1]);
  }

  const VERTEX = `
    attribute vec3 position; attribute vec3 normal;
    uniform mat4 view; uniform mat4 projection; uniform float pointSize;
    varying vec3 vNormal;
    void main() {
      vNormal = (view * vec4(normal, 0.0)).xyz;
      gl_Position = projection * view * vec4(position, 1.0);
      gl_PointSize = pointSize;
    }`;
  const FRAGMENT = `
    precision mediump float;
    uniform vec3 colour; uniform float lit;
    varying vec3 vNormal;
    void main() {
      vec3 n = normalize(vNormal + vec3(0.0, 0.0, 1e-6));
      float shade = mix(1.0, 0.3 + 0.7 * abs(dot(n, normalize(vec3(-0.3, 0.5, 1.0)))), lit);
      gl_FragColor = vec4(colour * shade, 1.0);
    }`;

  function compile(gl, type, text) {
    const s = gl.createShader(type);
    gl.shaderSource(s, text);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }

  // Triangles are expanded to unindexed vertices with one face normal each (flat shading, and no
  // need for 32-bit index support).
  function upload(gl, object) {
    const pos = decode(object.positions, Float32Array);
    const tri = object.triangles ? decode(object.triangles, Uint32Array) : new Uint32Array(0);
    let p = pos, n = new Float32Array(pos.length);
    if (tri.length > 0) {
      p = new Float32Array(tri.length * 3);
      n = new Float32Array(tri.length * 3);
      for (let t = 0; t < tri.length; t += 3) {
        const a = tri[t] * 3, b = tri[t + 1] * 3, c = tri[t + 2] * 3;
        const u = [pos[b] - pos[a], pos[b + 1] - pos[a + 1], pos[b + 2] - pos[a + 2]];
        const v = [pos[c] - pos[a], pos[c + 1] - pos[a + 1], pos[c + 2] - pos[a + 2]];
        const nx = u[1] * v[2] - u[2] * v[1], ny = u[2] * v[0] - u[0] * v[2], nz = u[0] * v[1] - u[1] * v[0];
        [a, b, c].forEach((src, k) => {
          const dst = (t + k) * 3;
          p[dst] = pos[src]; p[dst + 1] = pos[src + 1]; p[dst + 2] = pos[src + 2];
          n[dst] = nx; n[dst + 1] = ny; n[dst + 2] = nz;
        });
      }
    }
    const buffer = (data) => {
      const b = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      return b;
    };
    let radius = 0;
    for (let i = 0; i < pos.length; i += 3)
      radius = Math.max(radius, Math.hypot(pos[i], pos[i + 1], pos[i + 2]));
    const lines = object.name.startsWith("pairs");
    return {
      name: object.name, lines: lines, rgb: object.colour,
      positions: buffer(p), normals: buffer(n), count: p.length / 3,
      mode: tri.length > 0 ? gl.TRIANGLES : lines ? gl.LINES : gl.POINTS, lit: tri.length > 0 ? 1 : 0,
      colour: object.colour.map((c) => c / 255), radius: radius,
    };
  }

  try {
    const data = JSON.parse(source.textContent);
    const gl = canvas.getContext("webgl", { preserveDrawingBuffer: true, antialias: false });
    if (!gl) throw new Error("WebGL is not available in this browser");
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl, gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(program, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
    gl.useProgram(program);
    const loc = {
      position: gl.getAttribLocation(program, "position"),
      normal: gl.getAttribLocation(program, "normal"),
      view: gl.getUniformLocation(program, "view"),
      projection: gl.getUniformLocation(program, "projection"),
      pointSize: gl.getUniformLocation(program, "pointSize"),
      colour: gl.getUniformLocation(program, "colour"),
      lit: gl.getUniformLocation(program, "lit"),
    };
    const states = data.states.map((s) => ({ name: s.name, objects: s.objects.map((o) => upload(gl, o)) }));
    let radius = 1e-9;
    states.forEach((s) => s.objects.forEach((o) => { radius = Math.max(radius, o.radius); }));
    // Start from the front (-y), a little to the right and 20 degrees up; z is up.
    const HOME = { yaw: -0.35, pitch: -1.22 };
    const camera = { yaw: HOME.yaw, pitch: HOME.pitch, zoom: 1.0, state: states.length - 1 };

    function draw() {
      const w = canvas.clientWidth, h = canvas.clientHeight;
      if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.clearColor(0.97, 0.97, 0.98, 1.0);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      const aspect = canvas.width / Math.max(1, canvas.height);
      const half = (0.85 * radius) / camera.zoom;
      gl.uniformMatrix4fv(loc.projection, false, ortho(half * Math.max(aspect, 1), half / Math.min(aspect, 1), 2 * radius));
      gl.uniformMatrix4fv(loc.view, false, multiply(rotationX(camera.pitch), rotationZ(camera.yaw)));
      gl.uniform1f(loc.pointSize, 2.0);
      let drawn = 0, pairs = 0;
      for (const o of states[camera.state].objects) {
        if (o.lines) pairs += o.count / 2;
        gl.bindBuffer(gl.ARRAY_BUFFER, o.positions);
        gl.enableVertexAttribArray(loc.position);
        gl.vertexAttribPointer(loc.position, 3, gl.FLOAT, false, 0, 0);
        gl.bindBuffer(gl.ARRAY_BUFFER, o.normals);
        gl.enableVertexAttribArray(loc.normal);
        gl.vertexAttribPointer(loc.normal, 3, gl.FLOAT, false, 0, 0);
        gl.uniform3fv(loc.colour, o.colour);
        gl.uniform1f(loc.lit, o.lit);
        gl.drawArrays(o.mode, 0, o.count);
        drawn += o.count;
      }
      canvas.dataset.drawn = String(drawn);
      canvas.dataset.pairs = String(pairs);
      if (legend) {
        legend.textContent = "";
        states[camera.state].objects.filter((o) => o.lines).forEach((o) => {
          const item = document.createElement("span");
          const swatch = document.createElement("span");
          swatch.style.cssText = "display:inline-block;width:1.6em;height:.35em;vertical-align:middle;margin:0 .4em 0 1em;background:rgb(" + o.rgb.join(",") + ")";
          item.appendChild(swatch);
          item.appendChild(document.createTextNode(o.name));
          legend.appendChild(item);
        });
      }
      const r = canvas.getBoundingClientRect();
      canvas.dataset.rect = [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height].map(Math.round).join(",");
      if (status) status.textContent = states[camera.state].name + ": " + drawn + " vertices · drag to orbit, wheel to zoom, double-click to reset";
    }

    const buttons = document.getElementById("ffdkit-viewer-states");
    // The pair layer's legend (distance classes of the state shown), after the state buttons.
    const legend = states.some((s) => s.objects.some((o) => o.lines)) ? document.createElement("div") : null;
    if (legend) {
      legend.id = "ffdkit-viewer-legend";
      buttons.insertAdjacentElement("afterend", legend);
    }
    states.forEach((s, i) => {
      const b = document.createElement("button");
      b.textContent = s.name;
      b.addEventListener("click", () => { camera.state = i; draw(); });
      buttons.appendChild(b);
    });
    let drag = null;
    canvas.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY]; });
    window.addEventListener("mouseup", () => { drag = null; });
    window.addEventListener("mousemove", (e) => {
      if (!drag) return;
      camera.yaw += (e.clientX - drag[0]) * 0.01;
      camera.pitch = Math.max(-Math.PI, Math.min(0, camera.pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      draw();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      camera.zoom = Math.max(0.2, Math.min(50, camera.zoom * Math.exp(-e.deltaY * 0.001)));
      draw();
    }, { passive: false });
    canvas.addEventListener("dblclick", () => { camera.yaw = HOME.yaw; camera.pitch = HOME.pitch; camera.zoom = 1; draw(); });
    window.addEventListener("resize", draw);
    draw();
  } catch (err) {
    if (status) status.textContent = "viewer unavailable: " + err.message;
    console.error("ffdkit viewer: " + err.message);
  }
})();
