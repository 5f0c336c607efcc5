// 3-D flight path (three.js): the Moon, a graticule turning with it, the flown path, the lander and
// the landing site, in MCI with kilometres as units. The altitude can be exaggerated so the path
// shows against a Moon-sized sphere. Rendered on demand (new data, camera moves), never in a loop.

import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { cross, dot, norm, sub, unit, surfacePoint } from "./vec.js";

const KM = 1e-3;

export class View3D {
  /**
   * @param {HTMLElement} el container
   * @param {number} cap most path points
   */
  constructor(el, cap) {
    this.el = el;
    this.ok = false;
    this.cap = cap + 2;
    this.R = 1737.4; // km, replaced by the metadata's radius
    this.exag = 1;
    this.autoFit = true;
    this.follow = true;
    this.pathCount = 0;
    this.pathVersion = -1;
    this.lander = null; // [ux, uy, uz, alt_km]
    this.site = null; // km, MCI
    this.rot = 0;
    this.needsRender = true;
    this.framed = false;
    const unavailable = (why) => {
      const msg = document.createElement("div");
      msg.className = "muted center";
      msg.textContent = `3-D view unavailable (${why})`;
      el.replaceChildren(msg);
    };
    // Probe WebGL 2 first (three.js needs it): without it, say so instead of letting three.js fail.
    const canvas = document.createElement("canvas");
    let gl = null;
    try {
      // no MSAA: with a software GPU it multiplies the fill cost, and lines and points stay legible
      gl = canvas.getContext("webgl2", { alpha: false, depth: true, stencil: false, antialias: false });
    } catch {
      gl = null;
    }
    if (!gl) {
      unavailable("this browser has no WebGL 2");
      return;
    }
    try {
      this.renderer = new THREE.WebGLRenderer({ canvas, context: gl });
    } catch (e) {
      unavailable(e && e.message ? e.message : "no WebGL");
      return;
    }
    this.ok = true;
    const r = this.renderer;
    r.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    r.setClearColor(0x07090d, 1);
    el.appendChild(r.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100000);
    this.camera.position.set(0, -3 * this.R, 1.2 * this.R);
    this.camera.up.set(0, 0, 1);

    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -0.6, 0.5);
    this.scene.add(sun);

    this.moonGroup = new THREE.Group();
    this.scene.add(this.moonGroup);
    this.graticule = new THREE.Group();
    this.scene.add(this.graticule);
    this.buildMoon();

    const pathGeom = new THREE.BufferGeometry();
    this.pathPos = new Float32Array(this.cap * 3);
    pathGeom.setAttribute("position", new THREE.BufferAttribute(this.pathPos, 3).setUsage(THREE.DynamicDrawUsage));
    pathGeom.setDrawRange(0, 0);
    this.path = new THREE.Line(pathGeom, new THREE.LineBasicMaterial({ color: 0x4fc3f7 }));
    this.path.frustumCulled = false;
    this.scene.add(this.path);

    this.landerPts = this.marker(0xffeb3b, 9);
    this.sitePts = this.marker(0xff7043, 9);
    this.startPts = this.marker(0x81c784, 6);

    this.controls = null;
    this.makeControls();

    new ResizeObserver(() => this.resize()).observe(el);
    this.resize();
  }

  marker(color, size) {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3), 3));
    const p = new THREE.Points(g, new THREE.PointsMaterial({ color, size, sizeAttenuation: false, depthTest: false }));
    p.renderOrder = 2;
    p.visible = false;
    p.frustumCulled = false;
    this.scene.add(p);
    return p;
  }

  setMarker(p, v) {
    if (!this.ok) return;
    if (!v) {
      p.visible = false;
      return;
    }
    const a = p.geometry.attributes.position;
    a.array[0] = v[0];
    a.array[1] = v[1];
    a.array[2] = v[2];
    a.needsUpdate = true;
    p.visible = true;
  }

  buildMoon() {
    this.moonGroup.clear();
    this.graticule.clear();
    const R = this.R;
    const g = new THREE.SphereGeometry(R, 96, 64);
    g.rotateX(Math.PI / 2); // poles on z (the spin axis)
    const moon = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0x6a6f78 }));
    this.moonGroup.add(moon);
    // graticule every 10 degrees, just above the surface; it turns with the Moon
    const pts = [];
    const rr = R * 1.001;
    for (let lat = -80; lat <= 80; lat += 10) {
      for (let lon = 0; lon < 360; lon += 2) {
        pts.push(...surfacePoint(rr, lat, lon), ...surfacePoint(rr, lat, lon + 2));
      }
    }
    for (let lon = 0; lon < 360; lon += 10) {
      for (let lat = -90; lat < 90; lat += 2) {
        pts.push(...surfacePoint(rr, lat, lon), ...surfacePoint(rr, lat + 2, lon));
      }
    }
    const gg = new THREE.BufferGeometry();
    gg.setAttribute("position", new THREE.Float32BufferAttribute(pts, 3));
    this.graticule.add(
      new THREE.LineSegments(gg, new THREE.LineBasicMaterial({ color: 0x8a93a6, transparent: true, opacity: 0.25 })),
    );
    // prime meridian brighter
    const pm = [];
    for (let lat = -90; lat < 90; lat += 1) pm.push(...surfacePoint(rr, lat, 0), ...surfacePoint(rr, lat + 1, 0));
    const pg = new THREE.BufferGeometry();
    pg.setAttribute("position", new THREE.Float32BufferAttribute(pm, 3));
    this.graticule.add(new THREE.LineSegments(pg, new THREE.LineBasicMaterial({ color: 0xb0bccf, transparent: true, opacity: 0.5 })));
    this.needsRender = true;
  }

  makeControls() {
    if (this.controls) this.controls.dispose();
    const c = new OrbitControls(this.camera, this.renderer.domElement);
    c.enableDamping = false;
    c.zoomSpeed = 1.2;
    c.addEventListener("change", () => this.requestRender());
    c.addEventListener("start", () => {
      this.autoFit = false;
    });
    this.controls = c;
  }

  setRadius(Rm) {
    if (!this.ok || !Number.isFinite(Rm) || Rm <= 0) return;
    this.R = Rm * KM;
    this.buildMoon();
  }

  setExaggeration(k) {
    this.exag = k;
    this.pathVersion = -1; // rebuild
    this.needsRender = true;
  }

  /** Display position [km] of a point given as unit up vector and altitude [km]. */
  place(ux, uy, uz, altKm) {
    const d = this.R + this.exag * altKm;
    return [ux * d, uy * d, uz * d];
  }

  requestRender() {
    if (this.rafPending || !this.ok) return;
    this.rafPending = true;
    requestAnimationFrame(() => {
      this.rafPending = false;
      this.render();
    });
  }

  resize() {
    if (!this.ok) return;
    const w = Math.max(50, this.el.clientWidth);
    const h = Math.max(50, this.el.clientHeight);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  /**
   * New state of the view (called by the UI tick).
   * @param {import("./series.js").Series} path columns [.., ux, uy, uz, alt_km] at ci..ci+3
   * @param {number} ci first column of ux
   * @param {number[] | null} lander [ux, uy, uz, alt_km]
   * @param {number[] | null} siteKm site position, MCI [km]
   * @param {number} rot Moon rotation angle since t = 0 [rad]
   */
  update(path, ci, lander, siteKm, rot) {
    if (!this.ok) return;
    const n = Math.min(path.length, this.cap);
    const [cx, cy, cz, ca] = [path.cols[ci], path.cols[ci + 1], path.cols[ci + 2], path.cols[ci + 3]];
    let from = this.pathCount;
    if (path.version !== this.pathVersion) {
      from = 0;
      this.pathVersion = path.version;
    }
    if (from < n) {
      for (let i = from; i < n; i++) {
        const p = this.place(cx[i], cy[i], cz[i], ca[i]);
        this.pathPos[3 * i] = p[0];
        this.pathPos[3 * i + 1] = p[1];
        this.pathPos[3 * i + 2] = p[2];
      }
      const attr = this.path.geometry.attributes.position;
      attr.needsUpdate = true;
      this.path.geometry.setDrawRange(0, n);
      this.needsRender = true;
      if (n > 0) this.setMarker(this.startPts, this.place(cx[0], cy[0], cz[0], ca[0]));
    }
    this.pathCount = n;
    if (lander) {
      const lp = this.place(lander[0], lander[1], lander[2], lander[3]);
      this.setMarker(this.landerPts, lp);
      if (!this.framed) {
        this.frame(lander);
      }
      if (this.follow && !this.autoFit) {
        const t = this.controls.target;
        const d = [lp[0] - t.x, lp[1] - t.y, lp[2] - t.z];
        if (norm(d) > 1e-6) {
          t.set(lp[0], lp[1], lp[2]);
          this.camera.position.x += d[0];
          this.camera.position.y += d[1];
          this.camera.position.z += d[2];
          this.controls.update();
        }
      }
      this.needsRender = true;
    }
    if (siteKm) this.setMarker(this.sitePts, siteKm);
    if (rot !== this.rot) {
      this.rot = rot;
      this.graticule.rotation.z = rot;
      this.needsRender = true;
    }
    if (this.autoFit && this.framed) this.fit();
    // the stream redraws the view at most twice a second; the mouse redraws it at once
    if (this.needsRender && performance.now() - (this.lastRender ?? 0) >= 450) this.render();
  }

  /** Set the camera's up to the local vertical at the lander (a natural horizon). */
  frame(lander) {
    this.framed = true;
    this.camera.up.set(lander[0], lander[1], lander[2]).normalize();
    this.makeControls();
    this.fit();
  }

  /** Look at the whole path, the lander and the site from the side of the track. */
  fit() {
    if (!this.ok) return;
    const pts = [];
    const n = this.pathCount;
    for (const i of [0, Math.floor(n / 4), Math.floor(n / 2), Math.floor((3 * n) / 4), n - 1]) {
      if (i >= 0 && i < n) pts.push([this.pathPos[3 * i], this.pathPos[3 * i + 1], this.pathPos[3 * i + 2]]);
    }
    if (this.landerPts.visible) pts.push(Array.from(this.landerPts.geometry.attributes.position.array));
    if (this.sitePts.visible) pts.push(Array.from(this.sitePts.geometry.attributes.position.array));
    if (pts.length === 0) return;
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const p of pts) {
      for (let k = 0; k < 3; k++) {
        lo[k] = Math.min(lo[k], p[k]);
        hi[k] = Math.max(hi[k], p[k]);
      }
    }
    const c = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
    const size = Math.max(norm(sub(hi, lo)), 60);
    const up = unit(c);
    const first = pts[0];
    const last = pts[pts.length - 1];
    let track = sub(last, first);
    track = sub(track, up.map((u) => u * dot(track, up)));
    if (norm(track) < 1e-6) track = unit(cross([0, 0, 1], up));
    if (norm(track) < 1e-6) track = [1, 0, 0];
    const side = unit(cross(up, unit(track)));
    const d = size * 1.1 + 20;
    const cam = [c[0] + up[0] * d * 0.45 - side[0] * d, c[1] + up[1] * d * 0.45 - side[1] * d, c[2] + up[2] * d * 0.45 - side[2] * d];
    this.controls.target.set(c[0], c[1], c[2]);
    this.camera.position.set(cam[0], cam[1], cam[2]);
    this.controls.update();
    this.needsRender = true;
  }

  render() {
    if (!this.ok) return;
    this.needsRender = false;
    // depth range from the camera's distance to what it looks at (no logarithmic depth buffer:
    // it writes gl_FragDepth, which is slow without a real GPU)
    const d = this.camera.position.distanceTo(this.controls.target);
    const near = Math.max(0.001, d / 1000);
    const far = this.camera.position.length() + 2 * this.R;
    if (Math.abs(near - this.camera.near) > 1e-9 || Math.abs(far - this.camera.far) > 1e-6) {
      this.camera.near = near;
      this.camera.far = far;
      this.camera.updateProjectionMatrix();
    }
    this.renderer.render(this.scene, this.camera);
    this.lastRender = performance.now();
  }
}
