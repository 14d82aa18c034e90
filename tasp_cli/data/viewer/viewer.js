// tasp view: plays a plan bundle's timeline with three.js (the TASP_THREE global).
// The page's data (script#tasp-data) holds node shapes and sampled poses computed by
// tasp with the planner's kinematics, so this script only draws and interpolates.
// URL hash: #t=SECONDS (start there, paused), #step=N (the middle of step N),
// #play (start playing), #mask=robot (robot in flat magenta, the rest grey: for tests).
(function () {
  'use strict';
  const T = TASP_THREE;
  const D = JSON.parse(document.getElementById('tasp-data').textContent);
  const SEG = { head: '#3b82f6', skill: '#f59e0b', tail: '#10b981', navigate: '#8b5cf6' };
  const segColour = (kind) => SEG[kind] || '#9aa5b1';   // a kind this page does not know
  const MASK = '#ff00ff';
  const hash = parseHash();
  const mask = hash.mask === 'robot';
  const times = D.scene.times;
  const S = times.length;
  const duration = D.duration;
  const el = (id) => document.getElementById(id);

  function parseHash() {
    const out = {};
    for (const part of location.hash.replace(/^#/, '').split('&')) {
      if (!part) continue;
      const k = part.split('=')[0];
      out[decodeURIComponent(k)] = decodeURIComponent(part.slice(k.length + 1));
    }
    return out;
  }

  function b64(s, Type) {
    const bin = atob(s);
    const buf = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) buf[i] = bin.charCodeAt(i);
    return new Type(buf.buffer);
  }

  // ---------------------------------------------------------------- the 3D scene
  const canvas = el('view');
  const renderer = new T.WebGLRenderer({ canvas, antialias: !mask, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new T.Scene();
  scene.background = new T.Color(mask ? '#ffffff' : '#eef0f3');
  const camera = new T.PerspectiveCamera(45, 1, 0.02, 500);
  camera.up.set(0, 0, 1);
  const hemi = new T.HemisphereLight(0xffffff, 0x80868f, 2.0);
  hemi.position.set(0, 0, 1);
  scene.add(hemi);
  const sun = new T.DirectionalLight(0xffffff, 1.4);
  sun.position.set(3, -4, 8);
  scene.add(sun);

  const meshGeoms = D.scene.meshes.map((m) => {
    const g = new T.BufferGeometry();
    g.setAttribute('position', new T.BufferAttribute(b64(m.vertices, Float32Array), 3));
    g.setIndex(new T.BufferAttribute(b64(m.faces, Uint32Array), 1));
    g.computeVertexNormals();
    return g;
  });

  function geometry(sh) {
    let g;
    switch (sh.kind) {
      case 'box': return new T.BoxGeometry(sh.size[0], sh.size[1], sh.size[2]);
      case 'sphere': return new T.SphereGeometry(sh.radius, 24, 16);
      case 'cylinder': g = new T.CylinderGeometry(sh.radius, sh.radius, sh.length, 28); break;
      case 'capsule': g = new T.CapsuleGeometry(sh.radius, sh.length, 6, 16); break;
      default: return meshGeoms[sh.mesh];
    }
    g.rotateX(Math.PI / 2);   // three's axis is y, URDF's and PyBullet's is z
    return g;
  }

  function material(owner, rgba) {
    if (mask) {
      return owner === D.robot ? new T.MeshBasicMaterial({ color: MASK })
        : new T.MeshStandardMaterial({ color: '#c8ccd2', roughness: 1 });
    }
    const c = new T.Color().setRGB(rgba[0], rgba[1], rgba[2], 'srgb');
    return new T.MeshStandardMaterial({ color: c, roughness: 0.75, metalness: 0.05,
      transparent: rgba[3] < 1, opacity: rgba[3] });
  }

  const nodes = D.scene.nodes.map((n) => {
    const group = new T.Group();
    const mats = [];
    for (const sh of n.shapes) {
      const mat = material(n.owner, sh.rgba);
      mats.push(mat);
      const m = new T.Mesh(geometry(sh), mat);
      m.position.set(sh.local[0], sh.local[1], sh.local[2]);
      m.quaternion.set(sh.local[3], sh.local[4], sh.local[5], sh.local[6]);
      group.add(m);
    }
    if (n.pose) {
      group.position.set(n.pose[0], n.pose[1], n.pose[2]);
      group.quaternion.set(n.pose[3], n.pose[4], n.pose[5], n.pose[6]);
    }
    group.visible = !n.hidden;
    scene.add(group);
    return { spec: n, group, mats, robot: n.owner === D.robot,
             track: n.track ? b64(n.track, Float32Array) : null,
             shown: n.shown ? b64(n.shown, Uint8Array) : null };
  });
  const robotNodes = nodes.filter((n) => n.robot);

  // ---------------------------------------------------------------- camera
  const controls = new T.OrbitControls(camera, canvas);
  controls.enableDamping = false;
  function fitCamera() {
    // fit everything but large flat slabs (a floor, a rug): they would only add margin
    const box = new T.Box3(), part = new T.Box3(), size = new T.Vector3();
    for (const n of nodes) {
      if (!n.group.visible) continue;
      part.setFromObject(n.group).getSize(size);
      const across = Math.hypot(size.x, size.y);
      if (!n.robot && across > 1.5 && size.z < 0.1 * across) continue;
      box.union(part);
    }
    if (box.isEmpty()) for (const n of nodes) if (n.group.visible) box.expandByObject(n.group);
    const c = box.getCenter(new T.Vector3());
    const r = Math.max(box.getSize(new T.Vector3()).length() / 2, 0.5);
    const dist = r / Math.sin((camera.fov * Math.PI) / 360) * 0.85;
    const az = (-115 * Math.PI) / 180, elev = (62 * Math.PI) / 180;
    camera.position.set(c.x + dist * Math.cos(elev) * Math.cos(az),
      c.y + dist * Math.cos(elev) * Math.sin(az), c.z + dist * Math.sin(elev));
    controls.target.copy(c);
    controls.update();
  }
  function robotCentre() {
    const box = new T.Box3();
    for (const n of robotNodes) box.expandByObject(n.group);
    return box.getCenter(new T.Vector3());
  }

  // ---------------------------------------------------------------- time
  function locate(t) {
    if (t <= times[0]) return [0, 0];
    if (t >= times[S - 1]) return [S - 1, 0];
    let lo = 0, hi = S - 1;            // last sample at or before t: after an event's jump
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (times[mid] <= t) lo = mid; else hi = mid; }
    const dt = times[lo + 1] - times[lo];
    return [lo, dt > 0 ? (t - times[lo]) / dt : 0];
  }
  const qa = new T.Quaternion(), qb = new T.Quaternion();
  function pose(n, i, a) {
    const A = n.track, o = i * 7, p = Math.min(i + 1, S - 1) * 7;
    n.group.position.set(A[o] + a * (A[p] - A[o]), A[o + 1] + a * (A[p + 1] - A[o + 1]),
      A[o + 2] + a * (A[p + 2] - A[o + 2]));
    qa.set(A[o + 3], A[o + 4], A[o + 5], A[o + 6]);
    qb.set(A[p + 3], A[p + 4], A[p + 5], A[p + 6]);
    n.group.quaternion.copy(qa.slerp(qb, a));
  }
  function stepAt(t) {
    for (let k = D.steps.length - 1; k >= 0; k--) if (t >= D.steps[k].t0) return k;
    return -1;
  }

  let now = 0, playing = false, current = -2, last = null;
  function setTime(t) {
    now = Math.min(Math.max(t, 0), duration);
    const [i, a] = locate(now);
    const before = robotCentre();
    for (const n of nodes) {
      if (n.track) pose(n, i, a);
      if (n.shown) n.group.visible = n.shown[i] === 1;
    }
    if (el('follow').checked) {
      const d = robotCentre().sub(before);
      camera.position.add(d);
      controls.target.add(d);
      controls.update();
    }
    const k = stepAt(now);
    if (k !== current) { current = k; showStep(k); }
    el('clock').textContent = `${now.toFixed(1)} / ${duration.toFixed(1)} s`;
    el('scrub').value = String(Math.round((now / Math.max(duration, 1e-9)) * 10000));
    el('playhead').style.left = `${(now / Math.max(duration, 1e-9)) * 100}%`;
    render();
  }

  // ---------------------------------------------------------------- side panel
  const failed = D.report && D.report.failed_step;
  function stepText(s) { return `${s.skill}(${s.args.join(', ')})`; }
  function showStep(k) {
    document.querySelectorAll('#steps li').forEach((li, j) => li.classList.toggle('current', j === k));
    const s = D.steps[k];
    el('nowstep').textContent = s ? `${s.step}. ${stepText(s)}  [${s['class']}]` : '';
    const inFailed = s && failed === s.step;
    el('banner').classList.toggle('active', !!inFailed);
    if (!mask) {
      for (const n of robotNodes) for (const m of n.mats) m.emissive.set(inFailed ? '#7a0000' : '#000000');
    }
  }

  function buildPanel() {
    el('title').textContent = `${D.problem} (${D.robot})`;
    el('summary').textContent = `${D.steps.length} steps, ${duration.toFixed(1)} s, seed ${D.seed}, tasp ${D.tasp_version}`;
    el('legend').innerHTML = Object.entries(SEG).map(([k, c]) =>
      `<span><i style="background:${c}"></i>${k}</span>`).join('');
    const list = el('steps');
    for (const s of D.steps) {
      const li = document.createElement('li');
      li.dataset.step = String(s.step);
      if (failed === s.step) li.classList.add('failed');
      if (failed && s.step > failed) li.classList.add('not-run');
      const segs = s.segments.map((g) => `<div title="${g.kind}" style="flex:${Math.max(g.t1 - g.t0, 0.01)};background:${segColour(g.kind)}"></div>`).join('');
      const status = s.status ? `<div class="status">${esc(s.status)}${s.reason ? ': ' + esc(s.reason) : ''}</div>` : '';
      li.innerHTML = `<span class="skill">${s.step}. ${esc(s.skill)}</span>(${esc(s.args.join(', '))}) <span class="cls">${esc(s['class'])}</span>${status}<div class="segs">${segs}</div>`;
      li.addEventListener('click', () => { pause(); setTime(s.t0); });
      list.appendChild(li);
    }
    const bar = el('segments');
    for (const s of D.steps) {
      s.segments.forEach((g, j) => {
        const d = document.createElement('div');
        d.style.flex = String(Math.max(g.t1 - g.t0, 1e-6));
        d.style.background = segColour(g.kind);
        d.title = `${s.step}. ${stepText(s)}: ${g.kind} ${g.t0.toFixed(1)}-${g.t1.toFixed(1)} s`;
        if (j === 0) d.classList.add('step-start');
        if (failed === s.step) d.classList.add('failed');
        bar.appendChild(d);
      });
    }
    const facts = el('facts');
    if (!D.facts.length) el('facts-title').textContent = 'Learned facts: none';
    for (const f of D.facts) {
      const li = document.createElement('li');
      li.textContent = `${f.text}` + (f.objects.length ? ` [${f.objects.join(', ')}]` : '') + (f.found_at_step ? ` (learned at step ${f.found_at_step}: ${f.why})` : '');
      facts.appendChild(li);
    }
    if (D.report) {
      const b = el('banner');
      b.hidden = false;
      const s = failed ? D.steps[failed - 1] : null;
      b.textContent = s ? `simulation failed at step ${s.step}, ${stepText(s)}: ${s.status}${s.reason ? ' - ' + s.reason : ''}`
        : `simulation: ${D.report.status}${D.report.message ? ' - ' + D.report.message : ''}`;
    }
  }
  function esc(s) {
    return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
  }

  // ---------------------------------------------------------------- labels
  const labels = [];
  function buildLabels() {
    const owners = {};
    for (const n of nodes) if (!n.robot) (owners[n.spec.owner] = owners[n.spec.owner] || []).push(n);
    // a fact's whole text on the first object it names (the obstructer), its number
    // on the others
    const facts = {};
    D.facts.forEach((f, k) => f.objects.forEach((o, j) =>
      (facts[o] = facts[o] || []).push(j === 0 ? `fact ${k + 1}: ${f.text}` : `in fact ${k + 1}`)));
    for (const [name, ns] of Object.entries(owners)) {
      const div = document.createElement('div');
      const fact = facts[name];
      div.className = fact ? 'label fact' : 'label name';
      div.textContent = fact ? `${name} - ${fact.join('; ')}` : name;
      el('labels').appendChild(div);
      labels.push({ div, nodes: ns, fact: !!fact, dz: D.scene.label_height[name] || 0.1 });
    }
  }
  const v = new T.Vector3();
  function placeLabels() {
    const w = canvas.clientWidth, h = canvas.clientHeight, names = el('names').checked;
    for (const l of labels) {
      const n = l.nodes.find((x) => x.group.visible);
      const want = !mask && n && (l.fact || names);
      if (!want) { l.div.style.display = 'none'; continue; }
      v.copy(n.group.position); v.z += l.dz;
      v.project(camera);
      if (v.z > 1) { l.div.style.display = 'none'; continue; }
      l.div.style.display = '';
      l.div.style.left = `${((v.x + 1) / 2) * w}px`;
      l.div.style.top = `${((1 - v.y) / 2) * h}px`;
    }
  }

  // ---------------------------------------------------------------- render loop
  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (last && last[0] === w && last[1] === h) return;
    last = [w, h];
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
  function render() { resize(); renderer.render(scene, camera); placeLabels(); }
  function play() {
    if (now >= duration) setTime(0);
    playing = true; el('play').textContent = 'Pause';
    let prev = performance.now();
    const tick = (ts) => {
      if (!playing) return;
      setTime(now + ((ts - prev) / 1000) * Number(el('speed').value));
      prev = ts;
      if (now >= duration) pause(); else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
  function pause() { playing = false; el('play').textContent = 'Play'; }

  el('play').addEventListener('click', () => (playing ? pause() : play()));
  el('scrub').addEventListener('input', (e) => { pause(); setTime((Number(e.target.value) / 10000) * duration); });
  el('names').addEventListener('change', render);
  controls.addEventListener('change', () => { if (!playing) render(); });
  window.addEventListener('resize', render);
  document.addEventListener('keydown', (e) => { if (e.code === 'Space' && e.target.tagName !== 'INPUT') { e.preventDefault(); playing ? pause() : play(); } });

  buildPanel();
  buildLabels();
  setTime(0);
  fitCamera();
  let start = 0;
  if (hash.step && D.steps[Number(hash.step) - 1]) { const s = D.steps[Number(hash.step) - 1]; start = (s.t0 + s.t1) / 2; }
  if (hash.t !== undefined && hash.t !== '') start = Number(hash.t) || 0;
  setTime(start);
  if ('play' in hash) play();
  window.tasp = { setTime, play, pause, duration, steps: D.steps, get time() { return now; } };
  window.taspReady = true;
  document.body.dataset.taspReady = '1';
  document.body.dataset.taspTime = String(now);
})();
