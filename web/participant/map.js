/* tava — the town map (SVG): town blocks, the route through the sites, visited/current/next sites, the soldier,
 * and the armored robot that drives to the current site when it is used. Classic script: window.TavaMap. */
(function () {
  "use strict";
  const NS = "http://www.w3.org/2000/svg";
  const W = 640;
  const H = 400;

  function mulberry32(seed) {
    let a = seed >>> 0;
    return function () {
      a = (a + 0x6d2b79f5) >>> 0;
      let t = a;
      t = Math.imul(t ^ (t >>> 15), t | 1);
      t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
      return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
    };
  }

  /** Site positions in map units: the server's when it gives them, else a serpentine route over a grid. */
  function positions(n, seed, serverMap) {
    const raw = serverMap && (serverMap.sites || serverMap.route || serverMap.points || serverMap.positions);
    if (Array.isArray(raw) && raw.length >= n && n > 0) {
      const pts = raw.slice(0, n).map((p) => (Array.isArray(p) ? { x: +p[0], y: +p[1] } : { x: +p.x, y: +p.y }));
      if (pts.every((p) => isFinite(p.x) && isFinite(p.y))) {
        const xs = pts.map((p) => p.x);
        const ys = pts.map((p) => p.y);
        const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
        const sx = (W - 80) / Math.max(x1 - x0, 1e-9), sy = (H - 80) / Math.max(y1 - y0, 1e-9);
        // fill the map (abstract positions), but distort the aspect by at most 2×
        const s = Math.min(sx, sy);
        const kx = Math.min(sx, 2 * s), ky = Math.min(sy, 2 * s);
        const ox = (W - (x1 - x0) * kx) / 2, oy = (H - (y1 - y0) * ky) / 2;
        return pts.map((p) => ({ x: ox + (p.x - x0) * kx, y: oy + (p.y - y0) * ky }));
      }
    }
    const cols = Math.max(2, Math.min(8, Math.ceil(Math.sqrt(n * 1.6))));
    const rows = Math.max(1, Math.ceil(n / cols));
    const rnd = mulberry32((seed || 1) * 2654435761);
    const dx = (W - 100) / Math.max(cols - 1, 1);
    const dy = rows > 1 ? (H - 90) / (rows - 1) : 0;
    const out = [];
    for (let i = 0; i < n; i++) {
      const r = Math.floor(i / cols);
      let c = i % cols;
      if (r % 2 === 1) c = cols - 1 - c;
      out.push({ x: 50 + c * dx + (rnd() - 0.5) * dx * 0.25, y: (rows > 1 ? 45 + r * dy : H / 2) + (rnd() - 0.5) * 18 });
    }
    return out;
  }

  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }

  /**
   * render(container, {n, current (1-based), seed, map, label}) → controller with moveRobot().
   * Sites before `current` are shown as searched, `current` highlighted, later ones as still to come.
   */
  function render(container, o) {
    const n = o.n;
    const pts = positions(n, o.seed, o.map);
    const svg = el("svg", {
      viewBox: `0 0 ${W} ${H}`,
      class: "tava-map",
      role: "img",
      "aria-label": o.label || `Town map: site ${o.current} of ${n} on the route is highlighted`,
    });
    // Town ground and blocks (decoration, from the seed).
    el("rect", { x: 0, y: 0, width: W, height: H, rx: 14, class: "map-ground" }, svg);
    const rnd = mulberry32(((o.seed || 1) * 7919) >>> 0);
    const blocks = el("g", { class: "map-blocks", "aria-hidden": "true" }, svg);
    for (let bx = 12; bx < W - 30; bx += 58) {
      for (let by = 12; by < H - 30; by += 52) {
        if (rnd() < 0.45) continue;
        if (pts.some((p) => Math.abs(p.x - bx - 18) < 34 && Math.abs(p.y - by - 14) < 30)) continue;
        el("rect", { x: bx + rnd() * 8, y: by + rnd() * 8, width: 26 + rnd() * 16, height: 20 + rnd() * 12, rx: 3 }, blocks);
      }
    }
    // Route.
    const d = pts.map((p, i) => `${i ? "L" : "M"}${p.x.toFixed(1)},${p.y.toFixed(1)}`).join(" ");
    el("path", { d, class: "map-road" }, svg);
    const cur = Math.max(1, Math.min(n, o.current || 1));
    if (cur > 1) {
      const done = pts.slice(0, cur).map((p, i) => `${i ? "L" : "M"}${p.x.toFixed(1)},${p.y.toFixed(1)}`).join(" ");
      el("path", { d: done, class: "map-route-done" }, svg);
    }
    el("path", { d, class: "map-route" }, svg);
    // Sites.
    const sites = el("g", { class: "map-sites" }, svg);
    const scale = n <= 12 ? 1.5 : n <= 24 ? 1.2 : 1;
    pts.forEach((p, i) => {
      const k = i + 1;
      const cls = k < cur ? "site done" : k === cur ? "site current" : "site todo";
      const g = el("g", { class: cls, transform: `translate(${p.x.toFixed(1)},${p.y.toFixed(1)}) scale(${scale})` }, sites);
      if (k === cur) el("circle", { r: 19, class: "site-halo" }, g);
      // a small house
      el("path", { d: "M-9,3 L-9,-5 L0,-12 L9,-5 L9,3 Z", class: "site-house" }, g);
      if (k < cur) el("path", { d: "M-5,-3 L-1,1 L5,-6", class: "site-check" }, g);
      const t = el("text", { y: 17, class: "site-num" }, g);
      t.textContent = String(k);
    });
    // Soldier and robot.
    const here = pts[cur - 1];
    const from = cur > 1 ? pts[cur - 2] : { x: here.x - 40, y: here.y + 30 };
    const soldier = el("g", { class: "map-soldier", transform: `translate(${(here.x - 16).toFixed(1)},${(here.y + 2).toFixed(1)})` }, svg);
    el("circle", { r: 6, class: "soldier-body" }, soldier);
    const robot = el("g", { class: "map-robot", "aria-hidden": "true" }, svg);
    robot.style.transform = `translate(${from.x + 14}px, ${from.y + 10}px)`;
    el("rect", { x: -9, y: -7, width: 18, height: 12, rx: 3, class: "robot-body" }, robot);
    el("circle", { cx: -5, cy: 6, r: 3, class: "robot-wheel" }, robot);
    el("circle", { cx: 5, cy: 6, r: 3, class: "robot-wheel" }, robot);
    robot.style.opacity = "0";
    container.innerHTML = "";
    container.appendChild(svg);
    // The site numbers stay readable however small the map is drawn (a phone): at least 11 px on the screen
    // (13 px the current site's), in map units of their scaled group; the text sits below the house.
    const nums = [...svg.querySelectorAll(".site-num")];
    const fitNumbers = () => {
      const px = svg.getBoundingClientRect().width;
      if (!px) return;
      const unitsPerPx = W / px;
      nums.forEach((t) => {
        const current = t.parentNode.getAttribute("class").includes("current");
        const size = Math.max(current ? 12 : 10, ((current ? 13 : 11) * unitsPerPx) / scale);
        t.style.fontSize = `${size.toFixed(1)}px`;
        t.setAttribute("y", (9 + size * 0.8).toFixed(1));
      });
    };
    fitNumbers();
    if (window.ResizeObserver) new ResizeObserver(fitNumbers).observe(svg);
    return {
      svg,
      /** Show the armored robot driving to the current site; resolves when it has arrived. */
      moveRobot(ms) {
        return new Promise((resolve) => {
          robot.style.opacity = "1";
          robot.style.transition = `transform ${ms}ms ease-in-out`;
          // force a layout so the transition starts from the previous site
          robot.getBoundingClientRect();
          requestAnimationFrame(() => {
            robot.style.transform = `translate(${here.x + 14}px, ${here.y + 4}px)`;
          });
          setTimeout(resolve, ms);
        });
      },
      markSearched() {
        const g = sites.children[cur - 1];
        if (g) g.setAttribute("class", "site done current-done");
      },
    };
  }

  window.TavaMap = { render, positions };
})();
