/* rotlib-checker.js: the browser half of rotlib.exercises (pure logic, no DOM access).
 *
 * RotlibChecker.check(spec, text) -> {correct, feedback, hint}
 *
 * `spec` is rotlib.exercises.web_spec(id, seed), embedded in the page at build time. The text is
 * parsed strictly by the grammar of rotlib/exercises/parsing.py (a tokenizer and a recursive-descent
 * parser over a whitelist: numbers, pi, + - * / ^ **, parentheses, sin cos tan asin acos atan sqrt
 * exp, the spec's symbols, a trailing `deg` or `°`); nothing is evaluated as code (no eval, no
 * Function). The judge is that of rotlib/exercises/answers.py. Messages are plain text: callers must
 * show them with textContent, never as HTML. tests/fixtures/checker_cases.json keeps the Python
 * and JavaScript verdicts equal.
 */
(function (root) {
  "use strict";

  var MAX_TEXT = 2000, MAX_DEPTH = 40, MAX_NODES = 400, MAX_ITEMS = 64;
  var FUNCTIONS = ["sin", "cos", "tan", "asin", "acos", "atan", "sqrt", "exp"];
  var SINGLE_CHARS = "+-*/^()[],;°π";

  function AnswerError(message, hint) {
    this.message = message;
    this.hint = hint || "parse";
  }

  function quote(text, limit) {
    limit = limit || 24;
    text = String(text);
    if (text.length > limit) text = text.slice(0, limit - 3) + "...";
    var mark = text.indexOf("'") >= 0 ? '"' : "'";
    return mark + text + mark;
  }

  function normalizeText(text) {
    if (text.length > MAX_TEXT) {
      throw new AnswerError("The answer is too long (" + text.length + " characters; at most " + MAX_TEXT + ").");
    }
    text = text.replace(/\u2212/g, "-").replace(/^[ \t\n\r\f\v\u00a0]+|[ \t\n\r\f\v\u00a0]+$/g, "");
    if (!text) throw new AnswerError("The answer is empty.", "empty");
    return text;
  }

  function isDigit(ch) { return ch >= "0" && ch <= "9"; }
  function isAlnum(ch) { return /^[A-Za-z0-9]$/.test(ch); }

  function tokenize(text, symbols) {
    var tokens = [], i = 0, n = text.length, m;
    var numberRe = /([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?/y, nameRe = /[A-Za-z_][A-Za-z_0-9]*/y, hexRe = /0[xX][0-9a-fA-F]/y;
    while (i < n) {
      var ch = text[i];
      if (" \t\n\r\f\v\u00a0".indexOf(ch) >= 0) { i += 1; continue; }
      hexRe.lastIndex = i;
      if (hexRe.test(text)) {
        throw new AnswerError("Hexadecimal numbers such as " + quote(text.slice(i, i + 6)) + " are not accepted: write decimal numbers.");
      }
      numberRe.lastIndex = i;
      m = numberRe.exec(text);
      if (m) {
        var literal = m[0], end = i + literal.length;
        if (end < n && (isAlnum(text[end]) || text[end] === "." || text[end] === "_")) {
          nameRe.lastIndex = end;
          var tail = nameRe.exec(text), glued = tail ? tail[0] : "";
          if (glued && (symbols.indexOf(glued) >= 0 || FUNCTIONS.indexOf(glued) >= 0 || glued === "pi" || glued === "deg")) {
            if (glued !== "deg") {
              throw new AnswerError("Write a '*' for a product: " + quote(literal + "*" + glued) + ", not " + quote(literal + glued) + ".");
            }
          } else {
            var bad = /^[0-9A-Za-z_.]+/.exec(text.slice(i))[0];
            throw new AnswerError(quote(bad) + " is not a number: use digits, one decimal point and an exponent such as 1e-3.");
          }
        }
        if (!isFinite(parseFloat(literal))) {
          throw new AnswerError("The number " + quote(literal) + " is too large (it overflows a double).", "nonfinite");
        }
        tokens.push({type: "num", value: literal});
        i = end;
        continue;
      }
      nameRe.lastIndex = i;
      m = nameRe.exec(text);
      if (m) { tokens.push({type: "name", value: m[0]}); i += m[0].length; continue; }
      if (text.slice(i, i + 2) === "**") { tokens.push({type: "op", value: "^"}); i += 2; continue; }
      if (SINGLE_CHARS.indexOf(ch) >= 0) {
        tokens.push(ch === "π" ? {type: "name", value: "pi"} : {type: "op", value: ch});
        i += 1;
        continue;
      }
      throw new AnswerError("Unexpected character " + quote(ch) + ": use numbers, + - * / ^, parentheses and brackets.");
    }
    tokens.push({type: "end", value: null});
    return tokens;
  }

  var SPACE_SEPARATED = "Missing ',' before {}: separate numbers with commas and rows with ';', e.g. [1, -2, 0] " +
    "(a space or line break does not separate them, and 1 -2 reads as 1 - 2).";

  function Parser(text, symbols, numbersOnly) {
    this.symbols = symbols || [];
    this.numbersOnly = !!numbersOnly; // a numeric answer: a space between numbers is a missing comma
    this.tokens = tokenize(text, this.symbols);
    this.pos = 0;
    this.depth = 0;
    this.nodes = 0;
  }

  Parser.prototype = {
    peek: function () { return this.tokens[this.pos]; },
    take: function () { return this.tokens[this.pos++]; },
    isOp: function (ops) { var t = this.peek(); return t.type === "op" && ops.indexOf(t.value) >= 0; },
    describe: function (t) { return t.type === "end" ? "the end of the answer" : quote(t.value); },
    expect: function (op) {
      if (!this.isOp([op])) throw new AnswerError("Expected " + quote(op) + " but found " + this.describe(this.peek()) + ".");
      this.take();
    },
    node: function (parts) {
      this.nodes += 1;
      if (this.nodes > MAX_NODES) throw new AnswerError("The expression is too long (more than " + MAX_NODES + " parts).");
      return parts;
    },
    enter: function () {
      this.depth += 1;
      if (this.depth > MAX_DEPTH) throw new AnswerError("The expression is nested too deeply (more than " + MAX_DEPTH + " levels).");
    },
    expr: function () {
      this.enter();
      var left = this.term();
      while (this.isOp(["+", "-"])) {
        var op = this.take().value;
        left = this.node([op === "+" ? "add" : "sub", left, this.term()]);
      }
      this.depth -= 1;
      return left;
    },
    term: function () {
      var left = this.unary();
      while (this.isOp(["*", "/"])) {
        var op = this.take().value;
        left = this.node([op === "*" ? "mul" : "div", left, this.unary()]);
      }
      return left;
    },
    unary: function () {
      if (this.isOp(["+", "-"])) {
        var op = this.take().value;
        this.enter();
        var operand = this.unary();
        this.depth -= 1;
        return op === "+" ? operand : this.node(["neg", operand]);
      }
      return this.power();
    },
    power: function () {
      var base = this.postfix();
      if (this.isOp(["^"])) {
        this.take();
        this.enter();
        var exponent = this.unary();
        this.depth -= 1;
        return this.node(["pow", base, exponent]);
      }
      return base;
    },
    postfix: function () {
      var value = this.atom(), t = this.peek();
      if ((t.type === "op" && t.value === "°") || (t.type === "name" && t.value === "deg")) {
        this.take();
        value = this.node(["deg", value]);
      }
      t = this.peek();
      if (t.type === "num" && this.numbersOnly) throw new AnswerError(SPACE_SEPARATED.replace("{}", quote(t.value)));
      if (t.type === "num" || t.type === "name" || (t.type === "op" && (t.value === "(" || t.value === "["))) {
        throw new AnswerError("Missing operator before " + quote(t.value) + ": write '*' for a product.");
      }
      return value;
    },
    atom: function () {
      var t = this.take();
      if (t.type === "num") return this.node(["num", t.value]);
      if (t.type === "name") {
        if (t.value === "pi") return this.node(["num", "pi"]);
        if (FUNCTIONS.indexOf(t.value) >= 0) {
          this.expect("(");
          var argument = this.expr();
          this.expect(")");
          return this.node(["fn", t.value, argument]);
        }
        if (this.symbols.indexOf(t.value) >= 0) return this.node(["sym", t.value]);
        var allowed = this.symbols.concat(FUNCTIONS, ["pi"]).join(", ");
        throw new AnswerError("Unknown name " + quote(t.value) + ": allowed are " + allowed + ".");
      }
      if (t.type === "op" && t.value === "(") {
        var inner = this.expr();
        this.expect(")");
        return inner;
      }
      throw new AnswerError("Expected a number but found " + this.describe(t) + ".");
    },
    listBody: function () {
      var rows = [this.row()];
      while (this.isOp([";"])) { this.take(); rows.push(this.row()); }
      return rows.length === 1 ? rows[0] : rows;
    },
    row: function () {
      var items = [this.item()];
      while (this.isOp([","])) {
        this.take();
        items.push(this.item());
        if (items.length > MAX_ITEMS) throw new AnswerError("Too many components (more than " + MAX_ITEMS + ").", "shape");
      }
      return items;
    },
    item: function () {
      if (this.isOp(["["])) {
        this.take();
        this.enter();
        var body = this.listBody();
        this.depth -= 1;
        this.expect("]");
        return {list: body};
      }
      return this.expr();
    },
    finish: function () {
      if (this.peek().type !== "end") throw new AnswerError("Unexpected " + this.describe(this.peek()) + " after the answer.");
    }
  };

  function parseExpression(text, symbols) {
    var parser = new Parser(normalizeText(text), symbols);
    var tree = parser.expr();
    parser.finish();
    return tree;
  }

  // Brackets are marked {list: [...]} while parsing so that a bracketed list and a bare row differ.
  function unmark(value) {
    if (value && value.list !== undefined) return unmark(value.list);
    if (Array.isArray(value) && typeof value[0] === "string") return value; // an expression tree
    if (Array.isArray(value)) return value.map(unmark);
    return value;
  }

  function isTree(value) { return Array.isArray(value) && typeof value[0] === "string"; }

  function parseStructure(text) {
    var parser = new Parser(normalizeText(text), [], true);
    var body = parser.listBody();
    parser.finish();
    // body: a row (list of items) or a list of rows
    if (isTree(body)) return body;
    if (body.length === 1 && body[0] && body[0].list !== undefined) return unmark(body[0]);
    if (body.length === 1 && isTree(body[0])) return body[0];
    return unmark(body);
  }

  function checked(value) {
    if (!isFinite(value)) throw new AnswerError("A number in the answer is too large (overflow).", "nonfinite");
    return value;
  }

  function applyFunction(name, x) {
    if (name === "sqrt" && x < 0) throw new AnswerError("The square root of a negative number is not real.");
    if ((name === "asin" || name === "acos") && Math.abs(x) > 1) throw new AnswerError(name + " needs an argument between -1 and 1.");
    if (name === "exp" && x > 709) throw new AnswerError("exp of a number that large overflows.", "nonfinite");
    return checked(Math[name](x));
  }

  function evaluate(tree, env) {
    var kind = tree[0];
    if (kind === "num") return tree[1] === "pi" ? Math.PI : parseFloat(tree[1]);
    if (kind === "sym") return env[tree[1]];
    if (kind === "neg") return -evaluate(tree[1], env);
    if (kind === "deg") return checked(evaluate(tree[1], env) * Math.PI / 180);
    if (kind === "fn") return applyFunction(tree[1], evaluate(tree[2], env));
    var a = evaluate(tree[1], env), b = evaluate(tree[2], env);
    if (kind === "add") return checked(a + b);
    if (kind === "sub") return checked(a - b);
    if (kind === "mul") return checked(a * b);
    if (kind === "div") {
      if (b === 0) throw new AnswerError("Division by zero in the answer.");
      return checked(a / b);
    }
    if (a < 0 && b !== Math.trunc(b)) throw new AnswerError("A negative number raised to a fractional power is not a real number.");
    if (a === 0 && b < 0) throw new AnswerError("Division by zero in the answer (0 to a negative power).");
    return checked(Math.pow(a, b));
  }

  function evaluateStructure(value) {
    if (isTree(value)) return evaluate(value, {});
    return value.map(evaluateStructure);
  }

  function shapeOf(value) {
    if (!Array.isArray(value)) return [];
    if (value.length === 0) throw new AnswerError("An empty list has no components.", "shape");
    var shapes = value.map(shapeOf), first = JSON.stringify(shapes[0]);
    for (var i = 1; i < shapes.length; i++) {
      if (JSON.stringify(shapes[i]) !== first) {
        throw new AnswerError("The rows have different lengths: every row needs the same number of entries.", "shape");
      }
    }
    return [value.length].concat(shapes[0]);
  }

  // ---- the judge (rotlib/exercises/answers.py) --------------------------------------------------

  function flat(value) { return Array.isArray(value) ? [].concat.apply([], value.map(flat)) : [value]; }

  function wrapAngle(x) {
    var y = x - 2 * Math.PI * Math.round(x / (2 * Math.PI));
    return y === -Math.PI ? Math.PI : y;
  }

  function rotationChordAngle(a, r) {
    var fa = flat(a), fr = flat(r), s = 0;
    for (var i = 0; i < fa.length; i++) s += (fa[i] - fr[i]) * (fa[i] - fr[i]);
    var chord = Math.sqrt(s);
    if (!isFinite(chord)) return Infinity;
    return 2 * Math.asin(Math.min(1, chord / (2 * Math.SQRT2)));
  }

  function matmul(a, b) {
    var out = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (var i = 0; i < 3; i++) for (var j = 0; j < 3; j++) for (var k = 0; k < 3; k++) out[i][j] += a[i][k] * b[k][j];
    return out;
  }

  function elementary(axis, t) {
    var c = Math.cos(t), s = Math.sin(t);
    if (axis === "x") return [[1, 0, 0], [0, c, -s], [0, s, c]];
    if (axis === "y") return [[c, 0, s], [0, 1, 0], [-s, 0, c]];
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]];
  }

  // scipy's convention: "ZYX" (intrinsic) = Rz(a) Ry(b) Rx(c); "zyx" (extrinsic) = Rx(c) Ry(b) Rz(a)
  function eulerMatrix(angles, seq) {
    var letters = seq.toLowerCase().split(""), factors = letters.map(function (axis, i) { return elementary(axis, angles[i]); });
    if (seq === seq.toLowerCase()) factors.reverse();
    return matmul(matmul(factors[0], factors[1]), factors[2]);
  }

  function entriesClose(a, r, tol, rtol) {
    var fa = flat(a), fr = flat(r);
    for (var i = 0; i < fa.length; i++) {
      if (!(Math.abs(fa[i] - fr[i]) <= tol + rtol * Math.abs(fr[i]))) return false;
    }
    return true;
  }

  function negate(v) { return v.map(function (x) { return -x; }); }
  function norm(v) { return Math.sqrt(v.reduce(function (s, x) { return s + x * x; }, 0)); }

  function sameValues(values, target, rtol) {
    for (var i = 0; i < target.length; i++) {
      if (values[i] === null || !(Math.abs(values[i] - target[i]) <= rtol * (1 + Math.abs(target[i])))) return false;
    }
    return true;
  }

  function symbolicValues(spec, tree) {
    return spec.points.map(function (point) {
      var env = {};
      spec.symbols.forEach(function (name, i) { env[name] = point[i]; });
      try { return evaluate(tree, env); } catch (e) { if (e instanceof AnswerError) return null; throw e; }
    });
  }

  function matches(spec, value, target) {
    var kind = spec.kind, tol = spec.tol;
    if (kind === "symbolic") return sameValues(value, target, spec.rtol);
    if (kind === "angle") return Math.abs(wrapAngle(value - target)) <= tol;
    if (kind === "scalar" || kind === "vector" || kind === "matrix" || kind === "quaternion") {
      return entriesClose(value, target, tol, spec.rtol);
    }
    if (kind === "rotation_quat") {
      if (Math.abs(norm(value) - 1) > spec.norm_tol) return false;
      return entriesClose(value, target, tol, 0) || entriesClose(value, negate(target), tol, 0);
    }
    if (kind === "rotation_matrix") return rotationChordAngle(value, target) <= tol;
    if (kind === "euler") return rotationChordAngle(eulerMatrix(value, spec.seq), target) <= tol;
    if (kind === "yesno") return Number(value) === Number(target);
    throw new Error("unknown answer kind " + kind);
  }

  function swapcase(seq) {
    return seq.split("").map(function (ch) { return ch === ch.toUpperCase() ? ch.toLowerCase() : ch.toUpperCase(); }).join("");
  }

  function mistakeMatches(spec, value, mistake) {
    if (mistake.value !== undefined) {
      if (spec.kind === "rotation_quat") {
        return entriesClose(value, mistake.value, spec.tol, 0) || entriesClose(value, negate(mistake.value), spec.tol, 0);
      }
      return matches(spec, value, mistake.value);
    }
    var t = mistake.transform;
    if (t === "degrees") {
      var scaled = Array.isArray(value) ? value.map(function (x) { return x * Math.PI / 180; }) : value * Math.PI / 180;
      return matches(spec, scaled, spec.reference);
    }
    if (t === "normalize") {
      var n = norm(value);
      if (n === 0 || Math.abs(n - 1) <= spec.norm_tol) return false;
      return matches(spec, value.map(function (x) { return x / n; }), spec.reference);
    }
    if (t === "swapcase") return rotationChordAngle(eulerMatrix(value, swapcase(spec.seq)), spec.reference) <= spec.tol;
    if (t === "reverse") return matches(spec, value.slice().reverse(), spec.reference);
    throw new Error("unknown mistake transform " + t);
  }

  function describeShape(shape) {
    if (shape.length === 0) return "a single number";
    if (shape.length === 1) return "a list of " + shape[0] + " number" + (shape[0] !== 1 ? "s" : "");
    return "a " + shape.join("x") + " array";
  }

  function stripZeros(s) { return s.indexOf(".") >= 0 ? s.replace(/0+$/, "").replace(/\.$/, "") : s; }

  function fmt(x, digits) {  // Python's format(x, ".3g") (or another number of digits)
    digits = digits || 3;
    if (x === 0) return "0";
    var sci = Number(x).toExponential(digits - 1), parts = sci.split("e"), exp = parseInt(parts[1], 10);
    if (exp < -4 || exp >= digits) {
      return stripZeros(parts[0]) + "e" + (exp < 0 ? "-" : "+") + (Math.abs(exp) < 10 ? "0" : "") + Math.abs(exp);
    }
    return stripZeros(Number(x).toFixed(digits - 1 - exp));
  }

  function correctFeedback(spec) {  // what "correct" meant for this kind (the tolerance)
    var kind = spec.kind, tol = fmt(spec.tol || 0, 6);
    if (kind === "rotation_matrix" || kind === "euler") return "Within " + tol + " rad of the expected rotation.";
    if (kind === "rotation_quat") return "The same rotation as the answer (q and -q both count).";
    if (kind === "angle") return "Within " + tol + " rad of the answer (modulo 2π).";
    if (kind === "symbolic") return "Equal to the answer at every test point.";
    if (kind === "yesno") return "Right: " + yesNoWord(spec.reference) + ".";
    return "Every entry matches the answer within the tolerance.";
  }

  function genericFeedback(spec, value) {
    var kind = spec.kind, reference = spec.reference, angle;
    if (kind === "rotation_quat") {
      var n = norm(value);
      if (Math.abs(n - 1) > spec.norm_tol) return "Not a rotation quaternion: its norm is " + fmt(n, 4) + ", a rotation quaternion has norm 1.";
      return "Not correct: this unit quaternion is a different rotation.";
    }
    if (kind === "rotation_matrix") {
      var s = 0, det;
      for (var i = 0; i < 3; i++) for (var j = 0; j < 3; j++) {
        var dot = 0;
        for (var k = 0; k < 3; k++) dot += value[k][i] * value[k][j];
        s += Math.pow(dot - (i === j ? 1 : 0), 2);
      }
      var orth = Math.sqrt(s);
      if (orth > spec.orth_tol) return "Not a rotation matrix: its columns are not orthonormal (|R^T R - I| = " + fmt(orth) + ").";
      det = value[0][0] * (value[1][1] * value[2][2] - value[1][2] * value[2][1]) -
            value[0][1] * (value[1][0] * value[2][2] - value[1][2] * value[2][0]) +
            value[0][2] * (value[1][0] * value[2][1] - value[1][1] * value[2][0]);
      if (det < 0) return "Not a rotation matrix: its determinant is -1 (a reflection).";
      angle = rotationChordAngle(value, reference);
      return "Not correct: your rotation is " + fmt(angle) + " rad (" + fmt(angle * 180 / Math.PI) + "°) away from the answer.";
    }
    if (kind === "euler") {
      angle = rotationChordAngle(eulerMatrix(value, spec.seq), reference);
      return "Not correct: in the sequence " + spec.seq + " your angles give a rotation " + fmt(angle) + " rad (" +
        fmt(angle * 180 / Math.PI) + "°) away from the given one.";
    }
    if (kind === "angle") {
      return "Not correct: your angle is " + fmt(Math.abs(wrapAngle(value - reference))) + " rad away from the answer (radians expected).";
    }
    var fa = flat(value), fr = flat(reference), worst = 0;
    for (var m = 0; m < fa.length; m++) worst = Math.max(worst, Math.abs(fa[m] - fr[m]));
    return "Not correct: the largest difference from the answer is " + fmt(worst) + ".";
  }

  function judge(spec, value) {
    var i;
    if (spec.kind === "symbolic") {
      var values = symbolicValues(spec, value);
      if (matches(spec, values, spec.values)) return [true, correctFeedback(spec), null];
      for (i = 0; i < spec.mistakes.length; i++) {
        if (sameValues(values, spec.mistakes[i].value, spec.rtol)) return [false, spec.mistakes[i].message, spec.mistakes[i].hint];
      }
      if (values.some(function (v) { return v === null; })) return [false, "Not correct: your expression is undefined at some of the test points.", null];
      return [false, "Not correct: your expression differs from the answer at the test points.", null];
    }
    var shape = shapeOf(value);
    if (JSON.stringify(shape) !== JSON.stringify(spec.shape)) {
      return [false, "Expected " + spec.expect + "; you gave " + describeShape(shape) + ".", "shape"];
    }
    var entries = flat(value);
    if (entries.some(function (x) { return !isFinite(x); })) return [false, "The answer contains NaN or infinity; expected finite numbers.", "nonfinite"];
    if (entries.some(function (x) { return Math.abs(x) > 1e12; })) return [false, "The answer contains numbers larger than 1e12; that cannot be right here.", "nonfinite"];
    if (matches(spec, value, spec.reference)) return [true, correctFeedback(spec), null];
    var diagnose = Object.assign({}, spec, spec.diagnose || {});  // exact answers: mistakes still at the kind's tolerance
    for (i = 0; i < spec.mistakes.length; i++) {
      if (mistakeMatches(diagnose, value, spec.mistakes[i])) return [false, spec.mistakes[i].message, spec.mistakes[i].hint];
    }
    if (spec.kind === "yesno") return [false, "Not correct: the answer is not " + yesNoWord(value) + ".", null];
    return [false, genericFeedback(spec, value), null];
  }

  // Would reading each digit,digit comma as a decimal point give the expected shape? (Only then say so.)
  function commasAsPointsFit(text, spec) {
    if (!/[0-9],[0-9]/.test(text)) return false;
    var value;
    try {
      value = evaluateStructure(parseStructure(text.replace(/([0-9]),([0-9])/g, "$1.$2")));
    } catch (error) {
      if (error instanceof AnswerError) return false;
      throw error;
    }
    return JSON.stringify(shapeOf(value)) === JSON.stringify(spec.shape);
  }

  // Yes/no questions: yes/no, true/false (any case) or the numbers 1 and 0 (as rotlib/exercises/checker.py).
  var YES_NO_WORDS = {yes: 1, no: 0, "true": 1, "false": 0};
  var YES_NO_HELP = "Answer yes or no (true or false, 1 or 0 work too).";

  function yesNoWord(value) { return Number(value) === 1 ? "yes" : "no"; }

  function readYesNo(text) {  // -> [1 or 0, a note saying how a form other than yes/no was read]
    var word = text.replace(/\u2212/g, "-").replace(/^[ \t\n\r\f\v\u00a0]+|[ \t\n\r\f\v\u00a0]+$/g, "").toLowerCase();
    if (!word) throw new AnswerError("No answer yet: answer yes or no (true or false, 1 or 0 work too).", "empty");
    if (Object.prototype.hasOwnProperty.call(YES_NO_WORDS, word)) {
      var value = YES_NO_WORDS[word];
      return [value, word === "yes" || word === "no" ? "" : " ('" + word + "' was read as " + yesNoWord(value) + ".)"];
    }
    var number;
    try {
      number = evaluateStructure(parseStructure(word));
    } catch (error) {
      if (error instanceof AnswerError) throw new AnswerError(YES_NO_HELP, "parse");
      throw error;
    }
    if (typeof number !== "number" || (number !== 0 && number !== 1)) {
      throw new AnswerError(YES_NO_HELP + " A number other than 1 or 0 is neither.", "parse");
    }
    return [number, " (" + number + " was read as " + yesNoWord(number) + "; you can also type yes or no.)"];
  }

  function readText(text, spec) {
    if (spec.kind === "symbolic") return parseExpression(text, spec.symbols);
    var value = evaluateStructure(parseStructure(text));
    if (JSON.stringify(shapeOf(value)) !== JSON.stringify(spec.shape) && commasAsPointsFit(text, spec)) {
      throw new AnswerError("Use a decimal point, not a comma, inside a number (0.5, not 0,5): a comma separates components, and expected was " + spec.expect + ".");
    }
    return value;
  }

  var UNICODE_MINUS = "\u2212";
  var UNICODE_MINUS_NOTE = " (The sign '\u2212' was read as a minus, '-'.)";

  function check(spec, text) {
    var value, verdict;
    if (typeof text !== "string") return {correct: false, feedback: "No answer yet: type " + spec.expect + ".", hint: "empty"};
    var note = "";
    try {
      if (spec.kind === "yesno") {
        var read = readYesNo(text);
        value = read[0];
        note = read[1];
      } else {
        value = readText(text, spec);
      }
      verdict = judge(spec, value);
    } catch (e) {
      if (e instanceof AnswerError) return {correct: false, feedback: e.message, hint: e.hint};
      return {correct: false, feedback: "The answer could not be read; expected " + spec.expect + ".", hint: "type"};
    }
    var feedback = verdict[1];
    if (spec.kind === "yesno") feedback += note;
    else if (text.indexOf(UNICODE_MINUS) >= 0) feedback += UNICODE_MINUS_NOTE;
    return {correct: verdict[0], feedback: feedback, hint: verdict[2]};
  }

  var api = {check: check, parseExpression: parseExpression, parseStructure: parseStructure, evaluate: evaluate};
  root.RotlibChecker = api;
  if (typeof module !== "undefined" && module.exports) module.exports = api;
})(typeof self !== "undefined" ? self : this);
