// Euler angles (chapters/euler_angles.md): any of the 24 sequences, stepped through turn by turn, against
// the same turns in the reverse order, or against its twin (intrinsic "ABC" (a, b, c) = extrinsic "cba" (c, b, a)).
(function () {
  "use strict";
  const R = window.RotMath, E = window.RotlibExplorables;
  const ROT = { x: R.rotX, y: R.rotY, z: R.rotZ };
  const reversedSeq = (seq) => seq.split("").reverse().join("");
  const twinSeq = (seq) => (seq === seq.toUpperCase() ? reversedSeq(seq).toLowerCase() : reversedSeq(seq).toUpperCase());
  // The frames after 0, 1, 2, 3 elementary turns (intrinsic: post-multiply about moved axes; extrinsic: pre-multiply).
  function steps(seq, anglesRad) {
    const out = [R.identity()];
    const intrinsic = seq === seq.toUpperCase();
    seq.toLowerCase().split("").forEach((axis, i) => {
      const turn = ROT[axis](anglesRad[i]), last = out[out.length - 1];
      out.push(intrinsic ? R.matMul(last, turn) : R.matMul(turn, last));
    });
    return out;
  }
  function describe(seq) { return `${seq} (${seq === seq.toUpperCase() ? "intrinsic" : "extrinsic"})`; }
  E.register("euler", {
    defaults: { seq: "XYZ", angles: [60, 30, 0], compare: "reversed" },
    presets: [{ label: "Slides: 60° about X, 30° about Y, both orders", state: { seq: "XYZ", angles: [60, 30, 0], compare: "reversed" } }],
    build(ex) {
      ex.left = ex.view({ size: 280, extent: 1.3, label: "The frame after the chosen turns, with the intermediate frames", caption: "Chosen sequence" });
      ex.right = ex.view({ size: 280, extent: 1.3, label: "The frame after the comparison turns", caption: "Comparison" });
      ex.right.camera = ex.left.camera;
      const sync = (view, other) => { const turn = view.turnByScreen.bind(view); view.turnByScreen = (...args) => { turn(...args); other.camera = view.camera; ex.update("view"); }; };
      sync(ex.left, ex.right); sync(ex.right, ex.left);
      ex.presetButtons((state) => {
        if (state.seq) { ex.controls.seq.set(state.seq); }
        if (state.angles) { state.angles.forEach((a, i) => ex.controls[`a${i}`].set(a)); }
        if (state.compare) { ex.controls.compare.set(state.compare); }
        ex.controls.step.set(3);
      });
      const options = [];
      for (const s of R.SEQUENCES) { options.push([s, `${s} (intrinsic, moving axes)`]); }
      for (const s of R.SEQUENCES) { options.push([s.toLowerCase(), `${s.toLowerCase()} (extrinsic, fixed axes)`]); }
      ex.select("seq", "Sequence", options, ex.state.seq);
      const g = ex.group("Angles of the three turns, in the order written");
      ["first", "second", "third"].forEach((w, i) => ex.slider(`a${i}`, `${w} angle`, { value: ex.state.angles[i], parent: g }));
      ex.slider("step", "turns applied", { min: 0, max: 3, step: 1, value: 3, unit: "" });
      ex.select("compare", "Compare with", [["reversed", "the same turns in the reverse order"], ["twin", "its twin (extrinsic cba)"]], ex.state.compare);
    },
    update(ex) {
      const seq = ex.controls.seq.get(), angles = [0, 1, 2].map((i) => ex.controls[`a${i}`].get()), rad = angles.map(R.radians);
      const k = Math.round(ex.controls.step.get());
      const compare = ex.controls.compare.get();
      const otherSeq = compare === "twin" ? twinSeq(seq) : reversedSeq(seq);
      const otherAngles = [rad[2], rad[1], rad[0]];
      const mine = steps(seq, rad), theirs = steps(otherSeq, otherAngles);
      // After k of the 3 turns: the frames drawn, the matrices, the captions and the angle between all follow k.
      const M = k === 3 ? R.eulerToMatrix(rad, seq) : mine[k], N = k === 3 ? R.eulerToMatrix(otherAngles, otherSeq) : theirs[k];
      for (const [view, frames] of [[ex.left, mine], [ex.right, theirs]]) {
        view.clear();
        view.frame(R.identity(), { name: "A", dashed: true, faint: true });
        for (let i = 1; i < k; i++) { view.frame(frames[i], { faint: true }); }
        view.frame(frames[k], { name: k === 3 ? "B" : String(k) });
      }
      const turns = (s, a) => (k === 0 ? "no turn yet" : s.slice(0, k).split("").map((axis, i) => `${E.fmt(a[i], 1)}° about ${axis}`).join(", then "));
      const after = k === 3 ? "" : ` (first ${k} of 3 turns)`;
      const reversedAngles = [angles[2], angles[1], angles[0]];
      ex.left.svg.parentNode.querySelector("figcaption").textContent = `${describe(seq)}${after}: ${turns(seq, angles)}`;
      ex.right.svg.parentNode.querySelector("figcaption").textContent = `${describe(otherSeq)}${after}: ${turns(otherSeq, reversedAngles)}`;
      ex.table("left", `R of ${describe(seq)}${after}`, M, { digits: 4 });
      ex.table("right", `R of ${describe(otherSeq)}${after}`, N, { digits: 4 });
      const between = R.geodesicDistance(M, N);
      ex.value("between", `Angle between the two results${after}`, E.deg(between, 2));
      ex.say(`${describe(seq)} with ${angles.map((a) => E.fmt(a, 1)).join(", ")} degrees, after ${k} of 3 turns; ` +
        `${describe(otherSeq)} with the angles reversed, after ${k} of its 3 turns, ends ${E.deg(between, 1)} away` +
        (between < 1e-9 ? ": the same frame." : ": the order matters."));
    },
  });
})();
