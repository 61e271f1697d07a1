// Rotation arithmetic of the explorables: a port of rotlib's formulas (rotlib/*.py), same conventions.
// Right-handed frames, radians, active rotations (R v rotates v), A_R_B maps B- to A-coordinates,
// quaternions scalar-first [w, x, y, z] with the Hamilton product, Euler sequences as in rotlib and scipy:
// uppercase = intrinsic ("ZYX" = Rz(a) Ry(b) Rx(c)), lowercase = extrinsic ("zyx" = Rx(c) Ry(b) Rz(a)).
// Matrices are arrays of rows. Tested against rotlib on tests/fixtures/rotmath_cases.json (node).
(function (root, factory) {
  "use strict";
  if (typeof module === "object" && module.exports) { module.exports = factory(); } else { root.RotMath = factory(); }
})(typeof self !== "undefined" ? self : this, function () {
  "use strict";
  const PI = Math.PI;

  // ---- small linear algebra
  const dot = (u, v) => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
  const norm = (v) => Math.sqrt(v.reduce((s, x) => s + x * x, 0));
  const scale = (v, s) => v.map((x) => x * s);
  const add = (u, v) => u.map((x, i) => x + v[i]);
  const sub = (u, v) => u.map((x, i) => x - v[i]);
  const matVec = (R, v) => [R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2], R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],
    R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2]];
  // written out (no closures): a gyro run multiplies 12 000 of them in one redraw
  const mulRow = (a, B) => [a[0] * B[0][0] + a[1] * B[1][0] + a[2] * B[2][0], a[0] * B[0][1] + a[1] * B[1][1] + a[2] * B[2][1],
    a[0] * B[0][2] + a[1] * B[1][2] + a[2] * B[2][2]];
  const matMul = (A, B) => [mulRow(A[0], B), mulRow(A[1], B), mulRow(A[2], B)];
  const transpose = (A) => [[A[0][0], A[1][0], A[2][0]], [A[0][1], A[1][1], A[2][1]], [A[0][2], A[1][2], A[2][2]]];
  const column = (A, j) => [A[0][j], A[1][j], A[2][j]];
  const identity = () => [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
  const degrees = (rad) => rad * 180 / PI;
  const radians = (deg) => deg * PI / 180;

  function requireFinite(values, fn, what) {  // any nesting of arrays (no copies: a gyro run holds 12 000 rates)
    for (const x of values) {
      if (Array.isArray(x)) { requireFinite(x, fn, what); } else if (typeof x !== "number" || !Number.isFinite(x)) {
        throw new TypeError(`${fn}: ${what} must be finite numbers; got ${x}`);
      }
    }
  }

  // ---- elementary rotations (rotlib/elementary.py)
  function axisRotation(axis, theta) {
    requireFinite([theta], "rot", "theta");
    const c = Math.cos(theta), s = Math.sin(theta), j = (axis + 1) % 3, k = (axis + 2) % 3;
    const R = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    R[axis][axis] = 1; R[j][j] = c; R[j][k] = -s; R[k][j] = s; R[k][k] = c;
    return R;
  }
  const rotX = (t) => axisRotation(0, t), rotY = (t) => axisRotation(1, t), rotZ = (t) => axisRotation(2, t);

  // ---- Euler angles (rotlib/euler.py): every sequence relabelled to canonical XYZ or XYX
  const AXES = { X: 0, Y: 1, Z: 2 };
  const SEQUENCES = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"];

  const PARSED = new Map();  // parsed sequences (a redraw may convert thousands of angle triples)
  function parseSeq(seq, fn) {
    if (!PARSED.has(seq)) { PARSED.set(seq, parseSeqOnce(seq, fn)); }
    return PARSED.get(seq);
  }
  function parseSeqOnce(seq, fn) {
    if (typeof seq !== "string" || seq.length !== 3 || !(/^[XYZ]{3}$/.test(seq) || /^[xyz]{3}$/.test(seq)) ||
        seq[0] === seq[1] || seq[1] === seq[2]) {
      throw new RangeError(`${fn}: seq must be three axis letters, all uppercase (intrinsic) or all lowercase (extrinsic), no axis repeated twice in a row; got ${seq}`);
    }
    const extrinsic = seq === seq.toLowerCase();
    const letters = extrinsic ? seq.toUpperCase().split("").reverse() : seq.split("");
    let [first, second, third] = letters.map((l) => AXES[l]);
    const proper = first === third;
    if (proper) { third = 3 - first - second; }
    const sign = ((second - first) % 3 + 3) % 3 === 1 ? 1 : -1;
    return { perm: [first, second, third], sign, proper, extrinsic };
  }

  function eulerToMatrix(angles, seq) {
    const { perm, sign, proper, extrinsic } = parseSeq(seq, "eulerToMatrix");
    requireFinite(angles, "eulerToMatrix", "angles");
    const [a, b, c] = extrinsic ? [angles[2], angles[1], angles[0]] : angles;
    const sa = sign * Math.sin(a), ca = Math.cos(a), sb = sign * Math.sin(b), cb = Math.cos(b);
    const sc = sign * Math.sin(c), cc = Math.cos(c);
    let M;
    if (proper) {
      const cbsc = cb * sc, cbcc = cb * cc;
      M = [[cb, sb * sc, sb * cc], [sa * sb, ca * cc - sa * cbsc, -ca * sc - sa * cbcc],
        [-ca * sb, sa * cc + ca * cbsc, ca * cbcc - sa * sc]];
    } else {
      const sbcc = sb * cc, sbsc = sb * sc;
      M = [[cb * cc, -cb * sc, sb], [sa * sbcc + ca * sc, ca * cc - sa * sbsc, -sa * cb],
        [sa * sc - ca * sbcc, ca * sbsc + sa * cc, ca * cb]];
    }
    const R = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (let m = 0; m < 3; m++) { for (let n = 0; n < 3; n++) { R[perm[m]][perm[n]] = M[m][n]; } }
    return R;
  }

  const wrap = (x) => { if (x > PI) { x -= 2 * PI; } if (x <= -PI) { x += 2 * PI; } return x; };

  // Returns {angles, singular}: at an exact singularity the last angle of seq is 0 (rotlib warns there).
  function matrixToEulerDetailed(R, seq) {
    const { perm, sign, proper, extrinsic } = parseSeq(seq, "matrixToEuler");
    requireFinite(R, "matrixToEuler", "R");
    const M = (m, n) => R[perm[m]][perm[n]];
    let directY, directX, middle, useSum, angleSum, angleDiff;
    if (proper) {
      if (extrinsic) { directY = M(1, 0); directX = -sign * M(2, 0); } else { directY = M(0, 1); directX = sign * M(0, 2); }
      middle = Math.atan2(Math.hypot(directY, directX), M(0, 0));
      useSum = M(0, 0) >= 0;
      angleSum = Math.atan2(sign * (M(2, 1) - M(1, 2)), M(1, 1) + M(2, 2));
      angleDiff = Math.atan2(sign * (M(2, 1) + M(1, 2)), M(1, 1) - M(2, 2));
    } else {
      if (extrinsic) { directY = -sign * M(1, 2); directX = M(2, 2); } else { directY = -sign * M(0, 1); directX = M(0, 0); }
      middle = Math.atan2(sign * M(0, 2), Math.hypot(directY, directX));
      useSum = M(0, 2) >= 0;
      angleSum = Math.atan2(sign * (M(1, 0) + M(2, 1)), M(1, 1) - M(2, 0));
      angleDiff = Math.atan2(sign * (M(2, 1) - M(1, 0)), M(1, 1) + M(2, 0));
    }
    const singular = directY === 0 && directX === 0;
    const direct = singular ? 0 : wrap(Math.atan2(directY, directX));
    let a, c;
    if (extrinsic) { a = direct; c = wrap(useSum ? angleSum - direct : direct - angleDiff); } else {
      c = direct; a = wrap(useSum ? angleSum - direct : angleDiff + direct);
    }
    return { angles: extrinsic ? [c, middle, a] : [a, middle, c], singular };
  }
  const matrixToEuler = (R, seq) => matrixToEulerDetailed(R, seq).angles;

  // ---- quaternions (rotlib/quaternion.py)
  function quatMul(p, q) {
    const [pw, px, py, pz] = p, [qw, qx, qy, qz] = q;
    return [pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
      pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw];
  }
  const quatConj = (q) => [q[0], -q[1], -q[2], -q[3]];
  const quatDot = (p, q) => p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3];
  function quatNormalize(q) {
    const n = norm(q);
    if (!(n > 0)) { throw new RangeError("quatNormalize: q must be a non-zero quaternion [w, x, y, z]"); }
    return q.map((x) => x / n);
  }

  function quatToMatrix(q) {
    const [w, x, y, z] = q;
    const ww = w * w, xx = x * x, yy = y * y, zz = z * z;
    const sq = (ww + xx) + (yy + zz);
    if (!(sq > 0)) { throw new RangeError("quatToMatrix: q must be a non-zero quaternion [w, x, y, z]"); }
    const inv = 1 / sq, s = 2 * inv, sx = s * x, sy = s * y, sz = s * z;
    const wx = w * sx, wy = w * sy, wz = w * sz, xy = x * sy, xz = x * sz, yz = y * sz;
    return [[(ww + xx - yy - zz) * inv, xy - wz, xz + wy], [xy + wz, (ww - xx + yy - zz) * inv, yz - wx],
      [xz - wy, yz + wx, (ww - xx - yy + zz) * inv]];
  }

  function canonicalSign(w, x, y, z) {
    const leading = w !== 0 ? w : x !== 0 ? x : y !== 0 ? y : z;
    return leading < 0 || Object.is(leading, -0) ? -1 : 1;
  }

  function matrixToQuat(R) {
    const [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]] = R;
    const trace = r00 + r11 + r22;
    const diagonal = [1 + trace, 1 + 2 * r00 - trace, 1 + 2 * r11 - trace, 1 + 2 * r22 - trace];
    const k01 = r21 - r12, k02 = r02 - r20, k03 = r10 - r01, k12 = r01 + r10, k13 = r02 + r20, k23 = r12 + r21;
    let best = 0;
    for (let i = 1; i < 4; i++) { if (diagonal[i] > diagonal[best]) { best = i; } }
    const columns = [[diagonal[0], k01, k02, k03], [k01, diagonal[1], k12, k13], [k02, k12, diagonal[2], k23],
      [k03, k13, k23, diagonal[3]]];
    const [w, x, y, z] = columns[best];
    const s = canonicalSign(w, x, y, z) / Math.sqrt(w * w + x * x + y * y + z * z);
    return [w * s + 0, x * s, y * s, z * s];
  }

  function quatRotate(q, v) {
    const sq = (q[0] * q[0] + q[1] * q[1]) + (q[2] * q[2] + q[3] * q[3]);
    if (!(sq > 0)) { throw new RangeError("quatRotate: q must be a non-zero quaternion"); }
    const inv = 1 / Math.sqrt(sq);
    const w = q[0] * inv, ux = q[1] * inv, uy = q[2] * inv, uz = q[3] * inv;
    const [vx, vy, vz] = v;
    const tx = 2 * (uy * vz - uz * vy), ty = 2 * (uz * vx - ux * vz), tz = 2 * (ux * vy - uy * vx);
    return [vx + w * tx + (uy * tz - uz * ty), vy + w * ty + (uz * tx - ux * tz), vz + w * tz + (ux * ty - uy * tx)];
  }

  // ---- axis-angle (rotlib/axis_angle.py)
  function halfAngleSinCos(angle) {
    const t = Math.tan(0.25 * angle), inv = 1 / (1 + t * t);
    return [2 * t * inv, (1 - t) * (1 + t) * inv];
  }
  function unitAxis(axis, fn) {
    requireFinite(axis, fn, "axis");
    const n = norm(axis);
    if (!(n > 0)) { throw new RangeError(`${fn}: axis must be a non-zero 3-vector`); }
    return axis.map((x) => x / n);
  }
  function axisAngleToQuat(axis, angle) {
    const n = unitAxis(axis, "axisAngleToQuat");
    const [s, c] = halfAngleSinCos(angle);
    return [c, s * n[0], s * n[1], s * n[2]];
  }
  function axisAngleToMatrix(axis, angle) {
    const [x, y, z] = axis;
    const sq = (x * x + y * y) + z * z;
    if (!(sq > 0)) { throw new RangeError("axisAngleToMatrix: axis must be a non-zero 3-vector"); }
    const [s, c] = halfAngleSinCos(angle), k = s / Math.sqrt(sq);
    return quatToMatrix([c, k * x, k * y, k * z]);
  }
  function quatToAxisAngle(q) {
    const u = quatNormalize(q), sgn = canonicalSign(u[0], u[1], u[2], u[3]);
    const w = u[0] * sgn, v = [u[1] * sgn, u[2] * sgn, u[3] * sgn];
    const sinHalf = norm(v);
    const angle = 2 * Math.atan2(sinHalf, w);
    return { axis: sinHalf === 0 ? [1, 0, 0] : v.map((x) => x / sinHalf), angle };
  }
  const matrixToAxisAngle = (R) => quatToAxisAngle(matrixToQuat(R));
  function rodrigues(v, axis, angle) {
    const n = unitAxis(axis, "rodrigues");
    const [sh, ch] = halfAngleSinCos(angle), s = 2 * sh * ch, c1 = 2 * sh * sh;
    const along = dot(n, v), nxv = cross(n, v);
    return [0, 1, 2].map((i) => v[i] - c1 * v[i] + s * nxv[i] + c1 * along * n[i]);
  }
  // The three parts of Rodrigues' formula drawn by the explorable: (n.v) n, the perpendicular part and n x v.
  function rodriguesParts(v, axis) {
    const n = unitAxis(axis, "rodriguesParts");
    const parallel = scale(n, dot(n, v));
    return { parallel, perpendicular: sub(v, parallel), cross: cross(n, v) };
  }

  // ---- distances and interpolation (rotlib/quaternion.py, rotlib/matrix.py)
  const sinc = (x) => (x === 0 ? 1 : Math.sin(x) / x);
  const halfArc = (p, q) => 2 * Math.atan2(norm(p.map((x, i) => x - q[i])), norm(p.map((x, i) => x + q[i])));
  function aligned(q0, q1) {
    const p = quatNormalize(q0), q = quatNormalize(q1);
    return [p, quatDot(p, q) < 0 ? q.map((x) => -x) : q];
  }
  // Slerp along the great arc from unit q0 to unit q1 as given (no sign choice): the long way when q0.q1 < 0.
  function slerpArc(q0, q1, t) {
    const p = quatNormalize(q0), q = quatNormalize(q1);
    const omega = halfArc(p, q), inv = 1 / sinc(omega);
    const a = (1 - t) * sinc((1 - t) * omega) * inv, b = t * sinc(t * omega) * inv;
    return quatNormalize(p.map((x, i) => a * x + b * q[i]));
  }
  function slerp(q0, q1, t) { const [p, q] = aligned(q0, q1); return slerpArc(p, q, t); }
  // Normalized linear interpolation (chapters/interpolation.md): lerp of the aligned pair, normalized.
  function nlerp(q0, q1, t, shortWay = true) {
    let p = quatNormalize(q0), q = quatNormalize(q1);
    if (shortWay && quatDot(p, q) < 0) { q = q.map((x) => -x); }
    return quatNormalize(p.map((x, i) => (1 - t) * x + t * q[i]));
  }
  function quatDistance(q1, q2) { const [p, q] = aligned(q1, q2); return 2 * halfArc(p, q); }
  function angleFromMatrix(R) {
    const axial = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]];
    return Math.atan2(0.5 * norm(axial), 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1));
  }
  const rotationAngle = (R) => angleFromMatrix(R);
  function geodesicDistance(R1, R2) {
    let sq = 0;
    for (let i = 0; i < 3; i++) { for (let j = 0; j < 3; j++) { sq += (R1[i][j] - R2[i][j]) ** 2; } }
    const chord = Math.sqrt(sq) / (2 * Math.SQRT2);
    return chord < Math.SQRT1_2 ? 2 * Math.asin(Math.min(chord, 1)) : angleFromMatrix(matMul(transpose(R1), R2));
  }

  // ---- 2D (rotlib/complex2d.py): z = [x, y] for x + iy
  function complexRotate(z, theta) {
    const c = Math.cos(theta), s = Math.sin(theta);
    return [z[0] * c - z[1] * s, z[0] * s + z[1] * c];
  }

  // ---- gimbal lock (chapters/gimbal_lock.md, eq-euler-rates, eq-jacobian-sigma-min)
  // J_A of Z-Y-X angles: columns z, y' and x'' in world coordinates; omega = J_A [da, db, dc].
  function eulerRateJacobianZYX(angles) {
    const [a, b] = angles, sa = Math.sin(a), ca = Math.cos(a), sb = Math.sin(b), cb = Math.cos(b);
    return [[0, -sa, ca * cb], [0, ca, sa * cb], [1, 0, -sb]];
  }
  // Smallest singular value of J_A: sqrt(1 - |sin b|) = sqrt(2) sin(d / 2), with d the distance of b from the
  // nearest lock (+-90 degrees), written so that it keeps its digits right next to the lock.
  function gimbalSigmaMin(beta) {
    const r = ((beta - PI / 2) % PI + PI) % PI, d = Math.min(r, PI - r);
    return Math.SQRT2 * Math.sin(d / 2);
  }

  // ---- poses (rotlib/pose.py): 4x4 rigid transforms A_T_B = [[A_R_B, A_t_B], [0, 0, 0, 1]] as arrays of rows
  function poseMatrix(R, t) {
    requireFinite([R, t], "poseMatrix", "R and t");
    return [[...R[0], t[0]], [...R[1], t[1]], [...R[2], t[2]], [0, 0, 0, 1]];
  }
  const poseRotation = (T) => [T[0].slice(0, 3), T[1].slice(0, 3), T[2].slice(0, 3)];
  const poseTranslation = (T) => [T[0][3], T[1][3], T[2][3]];
  // [[R, t], [0, 1]]^-1 = [[R^T, -R^T t], [0, 1]] (eq-pose-inverse)
  function poseInv(T) {
    const Rt = transpose(poseRotation(T));
    return poseMatrix(Rt, scale(matVec(Rt, poseTranslation(T)), -1));
  }
  // The product left to right: poseCompose(A_T_B, B_T_C) = A_T_C (eq-pose-compose), as the 4x4 product.
  function poseCompose(...poses) {
    if (!poses.length) { throw new TypeError("poseCompose: needs at least one rigid transform"); }
    return poses.slice(1).reduce((A, B) => A.map((row) => [0, 1, 2, 3].map((j) => row[0] * B[0][j] + row[1] * B[1][j] + row[2] * B[2][j] + row[3] * B[3][j])),
      poses[0].map((row) => row.slice()));
  }
  // A_p = A_R_B B_p + A_t_B (eq-transform-points)
  function transformPoint(T, p) {
    return [0, 1, 2].map((i) => T[i][0] * p[0] + T[i][1] * p[1] + T[i][2] * p[2] + T[i][3]);
  }


  // ---- the exponential map (rotlib/rotvec.py): v = theta n -> exp([0, v / 2]) and exp([v]x)
  function rotvecToQuat(v) {
    requireFinite(v, "rotvecToQuat", "v");
    const x = 0.5 * v[0], y = 0.5 * v[1], z = 0.5 * v[2], phi = Math.sqrt(x * x + y * y + z * z);
    const [s, c] = halfAngleSinCos(2 * phi), k = phi > 0 ? s / phi : 1;
    return [c, k * x, k * y, k * z];
  }
  const rotvecToMatrix = (v) => quatToMatrix(rotvecToQuat(v));

  // ---- integrating an angular velocity (rotlib/angular_velocity.py, eq-euler-step, eq-exp-step)
  const isMatrix = (x) => Array.isArray(x[0]);
  const skew = (v) => [[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]];
  // The rotation whose first column is R's first column normalized, the second in the plane of the first two.
  function gramSchmidt(R) {
    const [a0, a1, a2] = [R[0][0], R[1][0], R[2][0]], [b0, b1, b2] = [R[0][1], R[1][1], R[2][1]];
    const na = Math.sqrt(a0 * a0 + a1 * a1 + a2 * a2), x0 = a0 / na, x1 = a1 / na, x2 = a2 / na;
    const d = x0 * b0 + x1 * b1 + x2 * b2, c0 = b0 - d * x0, c1 = b1 - d * x1, c2 = b2 - d * x2;
    const nc = Math.sqrt(c0 * c0 + c1 * c1 + c2 * c2), y0 = c0 / nc, y1 = c1 / nc, y2 = c2 / nc;
    return [[x0, y0, x1 * y2 - x2 * y1], [x1, y1, x2 * y0 - x0 * y2], [x2, y2, x0 * y1 - x1 * y0]];
  }
  // R + [inc]x R (world) or R + R [inc]x (body), the products written out term by term as matMul sums them
  // (the zero terms of [inc]x included, so the result is matMul's to the bit).
  function eulerMatrixStep(C, inc, world) {
    const [x, y, z] = inc;
    if (world) {  // rows of [inc]x: [0, -z, y], [z, 0, -x], [-y, x, 0]
      const S = [[0, -z, y], [z, 0, -x], [-y, x, 0]], out = [];
      for (let i = 0; i < 3; i++) {
        const [p, q, r] = S[i], row = [];
        for (let j = 0; j < 3; j++) { row.push(C[i][j] + (p * C[0][j] + q * C[1][j] + r * C[2][j])); }
        out.push(row);
      }
      return out;
    }
    const out = [];
    for (let i = 0; i < 3; i++) {
      const [a, b, c] = C[i];
      out.push([C[i][0] + (a * 0 + b * z + c * -y), C[i][1] + (a * -z + b * 0 + c * x), C[i][2] + (a * y + b * -x + c * 0)]);
    }
    return out;
  }
  const addMatrices = (A, B) => [[A[0][0] + B[0][0], A[0][1] + B[0][1], A[0][2] + B[0][2]],
    [A[1][0] + B[1][0], A[1][1] + B[1][1], A[1][2] + B[1][2]], [A[2][0] + B[2][0], A[2][1] + B[2][1], A[2][2] + B[2][2]]];
  // The orientations q0, q1, ..., qn (world_R_body) after each step of a piecewise-constant angular velocity:
  // omega, one [wx, wy, wz] (rad/s) per step, in the frame named; dt, seconds (a number or one per step);
  // method "exp" (exact for a constant rate) or "euler" (first order); renormalize: q / |q|, or Gram-Schmidt on
  // the columns of R, after every step. q0 a quaternion [w, x, y, z] (normalized) or a rotation matrix; the
  // result in the same representation.
  function integrateAngularVelocity(q0, omega, dt, frame = "world", method = "exp", renormalize = false) {
    const fn = "integrateAngularVelocity";
    if (frame !== "world" && frame !== "body") { throw new RangeError(`${fn}: frame must be "world" or "body"; got ${frame}`); }
    if (method !== "exp" && method !== "euler") { throw new RangeError(`${fn}: method must be "exp" or "euler"; got ${method}`); }
    requireFinite([q0, omega, dt], fn, "q0, omega and dt");
    const steps = typeof dt === "number" ? omega.map(() => dt) : dt;
    if (steps.length !== omega.length || steps.some((h) => !(h > 0))) { throw new RangeError(`${fn}: dt must be > 0, one per step or a number`); }
    const matrix = isMatrix(q0), world = frame === "world";
    let current = matrix ? q0.map((row) => row.slice()) : quatNormalize(q0);
    const out = [current];
    for (let k = 0; k < omega.length; k++) {
      const w = omega[k], h = steps[k], inc = [w[0] * h, w[1] * h, w[2] * h];
      if (method === "exp") {
        const step = matrix ? rotvecToMatrix(inc) : rotvecToQuat(inc);
        current = matrix ? (world ? matMul(step, current) : matMul(current, step)) : (world ? quatMul(step, current) : quatMul(current, step));
      } else if (matrix) {
        current = eulerMatrixStep(current, inc, world);
      } else {
        const half = [0, 0.5 * inc[0], 0.5 * inc[1], 0.5 * inc[2]], d = world ? quatMul(half, current) : quatMul(current, half);
        current = [current[0] + d[0], current[1] + d[1], current[2] + d[2], current[3] + d[3]];
      }
      if (renormalize) {
        if (matrix) { current = gramSchmidt(current); } else {
          const [a, b, c, e] = current, n = Math.sqrt(a * a + b * b + c * c + e * e);
          current = [a / n, b / n, c / n, e / n];
        }
      }
      out.push(current);
    }
    return out;
  }
  // max |R^T R - I|: how far a 3x3 matrix is from being orthogonal (chapters/angular_velocity.md).
  function orthogonalityDefect(R) {
    const P = matMul(transpose(R), R);
    let worst = 0;
    for (let i = 0; i < 3; i++) { for (let j = 0; j < 3; j++) { worst = Math.max(worst, Math.abs(P[i][j] - (i === j ? 1 : 0))); } }
    return worst;
  }

  // ---- rotations from data (rotlib/fitting.py): the top eigenvector of a symmetric 4x4 matrix
  // Cyclic Jacobi rotations (Numerical Recipes' jacobi): A = V D V^T to full accuracy; the eigenvector of the
  // largest eigenvalue, with matrix_to_quat's sign rule. A and V are flat Float64Arrays (row-major): nested
  // arrays made Chromium's V8 run this 10 to 30 times slower (the gyro measures 121 samples a redraw).
  function topEigenvector4(K) {
    const a = new Float64Array(16), v = new Float64Array(16);
    for (let i = 0; i < 4; i++) { v[5 * i] = 1; for (let j = 0; j < 4; j++) { a[4 * i + j] = K[i][j]; } }
    for (let sweep = 0; sweep < 60; sweep++) {
      let off = 0;
      for (let p = 0; p < 3; p++) { for (let q = p + 1; q < 4; q++) { off += Math.abs(a[4 * p + q]); } }
      if (off === 0) { break; }
      for (let p = 0; p < 3; p++) {
        for (let q = p + 1; q < 4; q++) {
          const apq = a[4 * p + q], g = 100 * Math.abs(apq), app = a[5 * p], aqq = a[5 * q];
          if (sweep > 3 && Math.abs(app) + g === Math.abs(app) && Math.abs(aqq) + g === Math.abs(aqq)) { a[4 * p + q] = a[4 * q + p] = 0; continue; }
          if (apq === 0) { continue; }
          const h = aqq - app;
          let t;
          if (Math.abs(h) + g === Math.abs(h)) { t = apq / h; } else {
            const theta = 0.5 * h / apq;
            t = 1 / (Math.abs(theta) + Math.sqrt(1 + theta * theta));
            if (theta < 0) { t = -t; }
          }
          const c = 1 / Math.sqrt(1 + t * t), s = t * c;
          for (let r = 0; r < 4; r++) {  // A <- J^T A J with J the rotation in the (p, q) plane
            const arp = a[4 * r + p], arq = a[4 * r + q];
            a[4 * r + p] = c * arp - s * arq; a[4 * r + q] = s * arp + c * arq;
          }
          for (let r = 0; r < 4; r++) {
            const apr = a[4 * p + r], aqr = a[4 * q + r];
            a[4 * p + r] = c * apr - s * aqr; a[4 * q + r] = s * apr + c * aqr;
          }
          a[4 * p + q] = a[4 * q + p] = 0;
          for (let r = 0; r < 4; r++) {
            const vrp = v[4 * r + p], vrq = v[4 * r + q];
            v[4 * r + p] = c * vrp - s * vrq; v[4 * r + q] = s * vrp + c * vrq;
          }
        }
      }
    }
    let best = 0;
    for (let i = 1; i < 4; i++) { if (a[5 * i] > a[5 * best]) { best = i; } }
    const e = [v[best], v[4 + best], v[8 + best], v[12 + best]], n = norm(e);
    const sgn = canonicalSign(...e) / n;
    return e.map((x) => x * sgn + 0);
  }
  // Davenport's matrix K(B) (eq-davenport): tr(R(q)^T B) = q^T K(B) q.
  function davenport(B) {
    let m = 0;
    for (const row of B) { for (const x of row) { m = Math.max(m, Math.abs(x)); } }
    const sc = m > 0 ? 1 / m : 1;
    const [[b00, b01, b02], [b10, b11, b12], [b20, b21, b22]] = B.map((row) => row.map((x) => x * sc));
    return [[b00 + b11 + b22, b21 - b12, b02 - b20, b10 - b01], [b21 - b12, b00 - b11 - b22, b01 + b10, b02 + b20],
      [b02 - b20, b01 + b10, b11 - b00 - b22, b12 + b21], [b10 - b01, b02 + b20, b12 + b21, b22 - b00 - b11]];
  }
  // The rotation nearest to M in the Frobenius norm (eq-nearest-rotation), as rotlib computes it.
  function nearestRotation(M) {
    requireFinite(M, "nearestRotation", "M");
    return quatToMatrix(topEigenvector4(davenport(M)));
  }
  // The weighted mean rotation (rotlib.rotation_mean): quaternions in, the top eigenvector of sum w q q^T / |q|^2
  // out (eq-quat-mean, blind to the signs); matrices in, the chordal mean nearest_rotation(sum w R) out
  // (eq-chordal-mean). weights: non-negative, not all zero (default equal).
  function rotationMean(rotations, weights = null) {
    const fn = "rotationMean";
    if (!Array.isArray(rotations) || !rotations.length) { throw new RangeError(`${fn}: rotations must hold at least one rotation`); }
    requireFinite(rotations, fn, "rotations");
    const w = weights === null ? rotations.map(() => 1) : weights;
    requireFinite(w, fn, "weights");
    if (w.length !== rotations.length || w.some((x) => x < 0) || !(w.reduce((s, x) => s + x, 0) > 0)) {
      throw new RangeError(`${fn}: weights must be one non-negative number per rotation, not all zero`);
    }
    if (isMatrix(rotations[0])) {
      const B = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
      rotations.forEach((R, k) => { for (let i = 0; i < 3; i++) { for (let j = 0; j < 3; j++) { B[i][j] += w[k] * R[i][j]; } } });
      return nearestRotation(B);
    }
    const M = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]];
    rotations.forEach((q, k) => {
      const sq = (q[0] * q[0] + q[1] * q[1]) + (q[2] * q[2] + q[3] * q[3]);
      if (!(sq > 0)) { throw new RangeError(`${fn}: a quaternion must not be zero`); }
      const f = w[k] / sq;
      for (let i = 0; i < 4; i++) { for (let j = 0; j < 4; j++) { M[i][j] += f * q[i] * q[j]; } }
    });
    return topEigenvector4(M);
  }

  return {
    dot, cross, norm, scale, add, sub, matVec, matMul, transpose, column, identity, degrees, radians,
    rotX, rotY, rotZ, SEQUENCES, eulerToMatrix, matrixToEuler, matrixToEulerDetailed,
    quatMul, quatConj, quatDot, quatNormalize, quatToMatrix, matrixToQuat, quatRotate,
    axisAngleToQuat, axisAngleToMatrix, quatToAxisAngle, matrixToAxisAngle, rodrigues, rodriguesParts,
    slerp, slerpArc, nlerp, quatDistance, rotationAngle, geodesicDistance, complexRotate,
    eulerRateJacobianZYX, gimbalSigmaMin, poseMatrix, poseInv, poseCompose, transformPoint,
    rotvecToQuat, rotvecToMatrix, skew, integrateAngularVelocity, orthogonalityDefect, nearestRotation, rotationMean,
  };
});
