// Small 3-vector helpers on plain arrays / typed arrays (MCI frame, see idl/common.idl).

export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const norm = (a) => Math.hypot(a[0], a[1], a[2]);
export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];

export function unit(a) {
  const n = norm(a);
  return n > 0 ? [a[0] / n, a[1] / n, a[2] / n] : [0, 0, 0];
}

/** Angle between two vectors [rad], robust near 0 and pi. */
export function angleBetween(a, b) {
  return Math.atan2(norm(cross(a, b)), dot(a, b));
}

/** Velocity relative to a surface spinning at w [rad/s] about z: v - (0,0,w) x r. */
export function relativeVelocity(v, r, w) {
  return [v[0] + w * r[1], v[1] - w * r[0], v[2]];
}

/** Rotate v by the Hamilton scalar-first quaternion q = [w, x, y, z]: q v conj(q). */
export function rotate(q, v) {
  const w = q[0];
  const qv = [q[1], q[2], q[3]];
  const t = scale(cross(qv, v), 2);
  const c = cross(qv, t);
  return [v[0] + w * t[0] + c[0], v[1] + w * t[1] + c[1], v[2] + w * t[2] + c[2]];
}

export const DEG = 180 / Math.PI;

/** Point on a sphere of radius R at latitude/longitude [deg], rotated by angle rot [rad] about z. */
export function surfacePoint(R, latDeg, lonDeg, rot = 0) {
  const lat = latDeg / DEG;
  const lon = lonDeg / DEG + rot;
  return [R * Math.cos(lat) * Math.cos(lon), R * Math.cos(lat) * Math.sin(lon), R * Math.sin(lat)];
}
