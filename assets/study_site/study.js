// The participant's page of a virtuesim study: consent → participant number → instructions →
// for each video of the participant's order, the video (played once, to its end) and the
// survey → the final page, which sends the answers to the study's server (`virtuesim study
// --serve`) and offers them as a CSV file.
//
// The study (the folder's study.json) comes from study-config.js as window.VIRTUESIM_STUDY, so
// the page works opened from a folder (file://) as well as from a web server. Progress is kept
// in localStorage: a reload continues where the participant stopped.
(function () {
  "use strict";

  // The columns of a responses file (src/study/responses.rs, HEADER).
  var HEADER = [
    "participant",
    "position",
    "condition",
    "item",
    "construct",
    "reverse",
    "response",
    "video_started_at",
    "video_ended_at",
    "answered_at",
    "watch_s",
    "survey_s",
  ];
  var ATTENTION_CONSTRUCT = "attention_check";
  var STORE_PREFIX = "virtuesim-study:";
  // A seek further than this from the position last played is undone (seconds).
  var SEEK_TOLERANCE_S = 0.3;
  // Delays before each try of sending the answers (ms).
  var SEND_DELAYS_MS = [0, 1000, 2500, 5000];
  var SEND_TIMEOUT_MS = 15000;

  var study = null; // window.VIRTUESIM_STUDY, checked
  var studyId = ""; // tells studies apart in localStorage
  var shown = []; // statements as shown: {id, text, construct, reverse}
  var order = []; // the participant's conditions
  var state = null; // the participant's progress (saved in localStorage)
  var participantFromUrl = null;
  var urlProblem = "";
  var watch = null; // the video page's playback bookkeeping

  function $(id) {
    return document.getElementById(id);
  }

  // ---------------------------------------------------------------------------------------
  // Storage (may be unavailable: private windows, some file:// setups; the study still runs)

  var storage = (function () {
    try {
      var s = window.localStorage;
      var probe = STORE_PREFIX + "probe";
      s.setItem(probe, "1");
      s.removeItem(probe);
      return s;
    } catch (e) {
      return null;
    }
  })();

  function storeKey(participant) {
    return STORE_PREFIX + studyId + ":" + participant;
  }

  function currentKey() {
    return STORE_PREFIX + studyId + ":current";
  }

  function loadState(participant) {
    if (!storage) return null;
    try {
      var s = JSON.parse(storage.getItem(storeKey(participant)) || "null");
      if (
        s &&
        s.participant === participant &&
        Array.isArray(s.rows) &&
        Number.isInteger(s.position) &&
        s.position >= 0 &&
        s.position <= order.length &&
        ["instructions", "video", "survey", "final"].indexOf(s.stage) >= 0
      ) {
        return s;
      }
    } catch (e) {
      // A damaged entry: start over.
    }
    return null;
  }

  function saveState() {
    if (!storage || !state) return;
    try {
      storage.setItem(storeKey(state.participant), JSON.stringify(state));
      if (state.stage === "final") {
        storage.removeItem(currentKey());
      } else {
        storage.setItem(currentKey(), String(state.participant));
      }
    } catch (e) {
      // Full or refused: the answers stay in the page.
    }
  }

  function clearState() {
    if (!storage || !state) return;
    try {
      storage.removeItem(storeKey(state.participant));
      if (storage.getItem(currentKey()) === String(state.participant)) {
        storage.removeItem(currentKey());
      }
    } catch (e) {
      // Nothing to do.
    }
  }

  // ---------------------------------------------------------------------------------------
  // The study's configuration

  function isObject(x) {
    return x !== null && typeof x === "object" && !Array.isArray(x);
  }

  function isText(x) {
    return typeof x === "string" && x.trim() !== "";
  }

  // CSV cells: no comma, quote or line break.
  function isCell(x) {
    return isText(x) && !/[",\r\n]/.test(x);
  }

  function isPlainId(x) {
    return typeof x === "string" && /^[a-z][a-z0-9_]{0,39}$/.test(x);
  }

  // Every problem of the configuration, as sentences (empty when it can be used).
  function configProblems(c) {
    var p = [];
    if (!isObject(c)) {
      return [
        "The study's settings (study-config.js, next to this page) are missing or could not be read.",
      ];
    }
    if (c.format !== 1) p.push("format is " + JSON.stringify(c.format) + ", not 1.");
    var names = [];
    if (!Array.isArray(c.conditions) || c.conditions.length === 0) {
      p.push("there are no videos (conditions).");
    } else {
      c.conditions.forEach(function (v, i) {
        var at = "conditions[" + i + "]";
        if (!isObject(v)) return p.push(at + " is not an object.");
        if (!isCell(v.condition)) p.push(at + ".condition is not a plain name.");
        else if (names.indexOf(v.condition) >= 0) p.push("condition " + v.condition + " is listed twice.");
        names.push(v.condition);
        if (!isText(v.video)) p.push(at + ".video is not a file name.");
        if (typeof v.duration_s !== "number" || !(v.duration_s > 0)) p.push(at + ".duration_s is not a duration.");
        if (!Array.isArray(v.captions)) {
          p.push(at + ".captions is not a list.");
        } else {
          v.captions.forEach(function (q, j) {
            if (
              !isObject(q) ||
              typeof q.start_s !== "number" ||
              typeof q.end_s !== "number" ||
              !(q.end_s >= q.start_s) ||
              typeof q.text !== "string"
            ) {
              p.push(at + ".captions[" + j + "] is not a caption (start_s, end_s, text).");
            }
          });
        }
      });
    }
    if (!Array.isArray(c.orders) || c.orders.length === 0) {
      p.push("there are no orders.");
    } else {
      var sorted = names.slice().sort().join("\n");
      c.orders.forEach(function (row, i) {
        if (!Array.isArray(row) || row.slice().sort().join("\n") !== sorted) {
          p.push("orders[" + i + "] is not an order of the videos.");
        }
      });
    }
    var s = c.survey;
    if (!isObject(s)) {
      p.push("there is no survey.");
      return p;
    }
    ["title", "consent", "instructions", "thanks"].forEach(function (k) {
      if (typeof s[k] !== "string") p.push("survey." + k + " is not a text.");
    });
    var sc = s.scale;
    if (
      !isObject(sc) ||
      !Number.isInteger(sc.min) ||
      !Number.isInteger(sc.max) ||
      sc.min >= sc.max ||
      sc.max - sc.min > 10 ||
      typeof sc.low !== "string" ||
      typeof sc.high !== "string"
    ) {
      p.push("survey.scale is not a scale (min < max, at most 11 points, low, high).");
    }
    var ids = [];
    if (!Array.isArray(s.items) || s.items.length === 0) {
      p.push("the survey has no statements.");
    } else {
      s.items.forEach(function (it, i) {
        var at = "survey.items[" + i + "]";
        if (!isObject(it)) return p.push(at + " is not a statement.");
        if (!isPlainId(it.id)) p.push(at + ".id is not a plain id.");
        else if (ids.indexOf(it.id) >= 0) p.push("statement " + it.id + " is listed twice.");
        ids.push(it.id);
        if (!isText(it.text)) p.push(at + ".text is empty.");
        if (!isCell(it.construct)) p.push(at + ".construct is not a plain id.");
        if (it.reverse !== undefined && typeof it.reverse !== "boolean") p.push(at + ".reverse is not true or false.");
      });
    }
    var a = s.attention_check;
    if (!isObject(a)) {
      p.push("the survey has no attention check.");
    } else {
      if (!isPlainId(a.id) || ids.indexOf(a.id) >= 0) p.push("survey.attention_check.id is not a plain id of its own.");
      if (!isText(a.text)) p.push("survey.attention_check.text is empty.");
      if (!Number.isInteger(a.position) || a.position < 0) p.push("survey.attention_check.position is not a position.");
      if (isObject(sc) && !(Number.isInteger(a.answer) && a.answer >= sc.min && a.answer <= sc.max)) {
        p.push("survey.attention_check.answer is not on the scale.");
      }
    }
    return p;
  }

  // The statements in the order a participant sees them: the attention check inserted at its
  // position (Survey::shown_order).
  function shownOrder(s) {
    var list = s.items.map(function (it) {
      return { id: it.id, text: it.text, construct: it.construct, reverse: it.reverse === true };
    });
    var a = s.attention_check;
    var at = Math.min(a.position, list.length);
    list.splice(at, 0, { id: a.id, text: a.text, construct: ATTENTION_CONSTRUCT, reverse: false });
    return list;
  }

  // The order participant p (from 1) sees: row (p − 1) mod rows (StudyDesign::order_of).
  function orderOf(p) {
    var row = study.orders[(p - 1) % study.orders.length];
    return row.map(function (name) {
      return study.conditions.filter(function (c) {
        return c.condition === name;
      })[0];
    });
  }

  // FNV-1a of a text, as 8 hex digits.
  function hash(text) {
    var h = 0x811c9dc5;
    for (var i = 0; i < text.length; i++) {
      h ^= text.charCodeAt(i);
      h = Math.imul(h, 0x01000193) >>> 0;
    }
    return ("0000000" + h.toString(16)).slice(-8);
  }

  function parseParticipant(text) {
    var t = String(text).trim();
    if (!/^[0-9]{1,9}$/.test(t)) return null;
    var n = parseInt(t, 10);
    return n >= 1 ? n : null;
  }

  // ---------------------------------------------------------------------------------------
  // Pages

  function show(id) {
    var pages = document.querySelectorAll(".page");
    for (var i = 0; i < pages.length; i++) pages[i].hidden = pages[i].id !== id;
    $("loading").hidden = true;
    window.scrollTo(0, 0);
    var h = document.querySelector("#" + id + " h1");
    if (h) h.focus({ preventScroll: true });
  }

  // Text with blank lines as paragraphs.
  function setProse(el, text) {
    el.textContent = "";
    String(text)
      .split(/\n\s*\n/)
      .forEach(function (para) {
        if (para.trim() === "") return;
        var p = document.createElement("p");
        p.textContent = para.trim();
        el.appendChild(p);
      });
  }

  function showError(lines) {
    var el = $("error-message");
    el.textContent = "";
    lines.slice(0, 8).forEach(function (line, i) {
      if (i > 0) el.appendChild(document.createElement("br"));
      el.appendChild(document.createTextNode(line));
    });
    if (lines.length > 8) {
      el.appendChild(document.createElement("br"));
      el.appendChild(document.createTextNode("… and " + (lines.length - 8) + " more problems."));
    }
    show("error");
  }

  function showConsent() {
    setProse($("consent-text"), study.survey.consent);
    show("consent");
  }

  function showParticipant() {
    var input = $("participant-input");
    if (urlProblem) {
      $("participant-problem").textContent = urlProblem;
    }
    show("participant");
    input.focus();
  }

  function begin(participant) {
    order = orderOf(participant);
    var saved = loadState(participant);
    if (saved) {
      resume(saved, true);
      return;
    }
    state = { participant: participant, position: 0, stage: "instructions", rows: [], answers: {} };
    saveState();
    showInstructions(false);
  }

  function resume(saved, note) {
    state = saved;
    state.answers = isObject(state.answers) ? state.answers : {};
    order = orderOf(state.participant);
    if (state.stage === "instructions") showInstructions(note);
    else if (state.stage === "video") showVideo(note);
    else if (state.stage === "survey") showSurvey();
    else showFinal();
  }

  function showInstructions(note) {
    setProse($("instructions-text"), study.survey.instructions);
    var n = order.length;
    $("instructions-count").textContent =
      "Participant " + state.participant + ": you will watch " + n + (n === 1 ? " video." : " videos.");
    var r = $("resume-note");
    r.hidden = !note;
    r.textContent = note ? "Welcome back: you are continuing where you stopped." : "";
    show("instructions");
  }

  // ---------------------------------------------------------------------------------------
  // The video page

  function clock(s) {
    if (!isFinite(s) || s < 0) s = 0;
    var m = Math.floor(s / 60);
    var r = Math.floor(s - 60 * m);
    return m + ":" + (r < 10 ? "0" : "") + r;
  }

  // VTTCue text is parsed as WebVTT: markup characters shown as written.
  function cueText(text) {
    return String(text).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
  }

  function videoUrl(path) {
    return String(path)
      .split("/")
      .map(function (part) {
        return encodeURIComponent(part);
      })
      .join("/");
  }

  function makeVideo(cond, label) {
    var v = document.createElement("video");
    v.id = "video";
    v.preload = "auto";
    v.controls = false;
    v.muted = false;
    v.defaultMuted = false;
    v.playsInline = true;
    v.setAttribute("playsinline", "");
    v.disablePictureInPicture = true;
    v.setAttribute("disablepictureinpicture", "");
    v.setAttribute("disableremoteplayback", "");
    v.setAttribute("controlslist", "nodownload nofullscreen noremoteplayback noplaybackrate");
    v.setAttribute("aria-label", label);
    v.addEventListener("contextmenu", function (e) {
      e.preventDefault();
    });
    v.src = videoUrl(cond.video);
    try {
      var track = v.addTextTrack("captions", "Captions", "en");
      cond.captions.forEach(function (c) {
        track.addCue(new VTTCue(c.start_s, Math.max(c.end_s, c.start_s + 0.05), cueText(c.text)));
      });
      track.mode = "showing";
    } catch (e) {
      // A browser without VTTCue: the video still plays, without captions.
    }
    return v;
  }

  function showVideo(note) {
    var n = order.length;
    var pos = state.position;
    var cond = order[pos];
    var label = "Video " + (pos + 1) + " of " + n;
    $("watch-heading").textContent = label;
    var v = makeVideo(cond, label);
    $("video-frame").replaceChildren(v);
    state.started_at = null;
    state.started_ms = null;
    watch = {
      video: v,
      duration: cond.duration_s,
      lastTime: 0,
      maxTime: 0,
      ended: false,
      seeksUndone: 0,
      playRequested: false,
      sampledAt: performance.now(),
    };
    var play = $("play");
    play.hidden = false;
    play.disabled = false;
    play.textContent = "Play the video";
    status(
      (note ? "Welcome back: this video starts again from its beginning. " : "") +
        "Press the button when you are ready. The video plays once, with sound, and cannot be paused; the questions follow when it ends."
    );
    progress();
    v.addEventListener("playing", onPlaying);
    v.addEventListener("pause", onPause);
    v.addEventListener("seeking", onSeeking);
    v.addEventListener("ratechange", onRateChange);
    v.addEventListener("volumechange", onVolumeChange);
    v.addEventListener("ended", onEnded);
    v.addEventListener("timeupdate", progress);
    v.addEventListener("waiting", function () {
      if (watch && watch.video === v && watch.playRequested && !watch.ended) status("Loading the video…");
    });
    v.addEventListener("error", function () {
      if (!watch || watch.video !== v) return;
      var code = v.error ? v.error.code : 0;
      var why =
        code === 4
          ? "the file is missing or this browser cannot play it"
          : code === 2
            ? "it could not be loaded"
            : code === 3
              ? "it could not be decoded"
              : "an error " + code;
      status("The video cannot be played (" + why + "). Please tell the researcher.", true);
      play.hidden = true;
    });
    show("watch");
    requestAnimationFrame(tick);
  }

  function status(text, problem) {
    var s = $("video-status");
    s.textContent = text;
    s.className = problem ? "problem" : "note";
  }

  function duration() {
    var d = watch.video.duration;
    return isFinite(d) && d > 0 ? d : watch.duration;
  }

  function progress() {
    if (!watch) return;
    var v = watch.video;
    var d = duration();
    var t = watch.ended ? d : Math.min(v.currentTime, d);
    var pct = d > 0 ? Math.max(0, Math.min(100, (100 * t) / d)) : 0;
    $("video-progress-bar").style.width = pct.toFixed(2) + "%";
    var bar = $("video-progress");
    bar.setAttribute("aria-valuenow", String(Math.round(pct)));
    bar.setAttribute("aria-valuetext", clock(t) + " of " + clock(d));
    $("video-time").textContent = clock(t) + " / " + clock(d);
  }

  // Samples the position played (for undoing seeks) and draws the progress bar.
  function tick() {
    if (!watch || watch.ended || $("watch").hidden) return;
    var v = watch.video;
    var now = performance.now();
    if (!v.seeking && watch.playRequested) {
      // Only a position reachable by playing since the last sample (a seek is undone, not
      // taken as the new position).
      var t = v.currentTime;
      var reach = (now - watch.sampledAt) / 1000 + SEEK_TOLERANCE_S;
      if (t >= watch.lastTime - SEEK_TOLERANCE_S && t - watch.lastTime <= reach) {
        watch.lastTime = t;
        watch.maxTime = Math.max(watch.maxTime, t);
      }
    }
    watch.sampledAt = now;
    progress();
    requestAnimationFrame(tick);
  }

  function startPlaying() {
    var v = watch.video;
    watch.playRequested = true;
    var play = $("play");
    play.disabled = true;
    var p = v.play();
    if (p && p.catch) {
      p.catch(function (err) {
        if (watch.video !== v || watch.ended) return;
        play.disabled = false;
        play.hidden = false;
        play.textContent = state.started_ms ? "Continue the video" : "Play the video";
        status(
          "The browser did not start the video (" +
            (err && err.name ? err.name : "refused") +
            "). Please press the button again.",
          true
        );
      });
    }
  }

  function onPlaying() {
    if (!watch || this !== watch.video) return;
    if (!state.started_ms) {
      state.started_ms = Date.now();
      state.started_at = new Date(state.started_ms).toISOString();
    }
    $("play").hidden = true;
    status("Playing. The questions appear when the video ends.");
  }

  // Paused by the browser (not by the participant: there are no controls): play on.
  function onPause() {
    var v = this;
    if (!watch || v !== watch.video || watch.ended || v.ended) return;
    var p = v.play();
    if (p && p.catch) {
      p.catch(function () {
        if (watch.video !== v || watch.ended) return;
        var play = $("play");
        play.hidden = false;
        play.disabled = false;
        play.textContent = "Continue the video";
        status('The browser paused the video. Please press "Continue the video".', true);
      });
    }
  }

  // No skipping: a seek away from the position played is undone.
  function onSeeking() {
    var v = this;
    if (!watch || v !== watch.video || watch.ended) return;
    if (Math.abs(v.currentTime - watch.lastTime) > SEEK_TOLERANCE_S) {
      watch.seeksUndone += 1;
      v.dataset.seeksUndone = String(watch.seeksUndone);
      v.currentTime = watch.lastTime;
    }
  }

  function onRateChange() {
    var v = this;
    if (v.playbackRate !== 1) v.playbackRate = 1;
    if (v.defaultPlaybackRate !== 1) v.defaultPlaybackRate = 1;
  }

  function onVolumeChange() {
    if (this.muted) this.muted = false;
  }

  // Seconds of the video actually played.
  function playedSeconds(v) {
    var s = 0;
    for (var i = 0; i < v.played.length; i++) s += v.played.end(i) - v.played.start(i);
    return s;
  }

  function onEnded() {
    var v = this;
    if (!watch || v !== watch.video || watch.ended) return;
    if (playedSeconds(v) < duration() - 0.75) {
      // Reached the end without playing it (a skip that got through): back to where it was.
      v.currentTime = watch.lastTime;
      v.play();
      return;
    }
    watch.ended = true;
    var now = Date.now();
    if (!state.started_ms) {
      state.started_ms = now - 1000 * duration();
      state.started_at = new Date(state.started_ms).toISOString();
    }
    state.ended_ms = now;
    state.ended_at = new Date(now).toISOString();
    state.stage = "survey";
    state.answers = {};
    progress();
    saveState();
    showSurvey();
  }

  // ---------------------------------------------------------------------------------------
  // The survey page

  function showSurvey() {
    var s = study.survey;
    var n = order.length;
    var pos = state.position;
    var sc = s.scale;
    $("survey-heading").textContent = s.title || "Questions";
    $("survey-about").textContent = "About video " + (pos + 1) + " of " + n + ".";
    $("survey-scale").textContent =
      "For each statement, choose a number from " +
      sc.min +
      (sc.low ? " (" + sc.low + ")" : "") +
      " to " +
      sc.max +
      (sc.high ? " (" + sc.high + ")" : "") +
      ".";
    var box = $("survey-items");
    box.textContent = "";
    var points = sc.max - sc.min + 1;
    shown.forEach(function (st, k) {
      var fs = document.createElement("fieldset");
      fs.className = "item";
      fs.id = "item-" + st.id;
      var legend = document.createElement("legend");
      legend.textContent = k + 1 + ". " + st.text;
      fs.appendChild(legend);
      var scale = document.createElement("div");
      scale.className = "scale";
      scale.style.setProperty("--points", String(points));
      for (var v = sc.min; v <= sc.max; v++) {
        var label = document.createElement("label");
        label.className = "point";
        var input = document.createElement("input");
        input.type = "radio";
        input.name = st.id;
        input.value = String(v);
        input.id = st.id + "-" + v;
        if (state.answers[st.id] === v) input.checked = true;
        label.htmlFor = input.id;
        var num = document.createElement("span");
        num.textContent = String(v);
        label.appendChild(input);
        label.appendChild(num);
        var anchor = v === sc.min ? sc.low : v === sc.max ? sc.high : "";
        if (anchor) {
          var an = document.createElement("span");
          an.className = "anchor-inline";
          an.textContent = anchor;
          label.appendChild(an);
        }
        scale.appendChild(label);
      }
      fs.appendChild(scale);
      var anchors = document.createElement("div");
      anchors.className = "anchors";
      anchors.setAttribute("aria-hidden", "true");
      var lo = document.createElement("span");
      lo.textContent = sc.low;
      var hi = document.createElement("span");
      hi.textContent = sc.high;
      anchors.appendChild(lo);
      anchors.appendChild(hi);
      fs.appendChild(anchors);
      box.appendChild(fs);
    });
    $("survey-submit").textContent = pos + 1 === n ? "Finish" : "Next video";
    updateSurvey();
    show("survey");
  }

  function answered() {
    return shown.filter(function (st) {
      return Number.isInteger(state.answers[st.id]);
    }).length;
  }

  function updateSurvey() {
    var done = answered();
    var left = shown.length - done;
    shown.forEach(function (st) {
      var fs = $("item-" + st.id);
      if (fs) fs.classList.toggle("answered", Number.isInteger(state.answers[st.id]));
    });
    $("survey-submit").disabled = left > 0;
    $("survey-remaining").textContent =
      left === 0
        ? "All statements answered."
        : left === 1
          ? "1 statement left to answer."
          : left + " statements left to answer.";
  }

  function onSurveyChange(e) {
    var t = e.target;
    if (!t || t.type !== "radio" || !state) return;
    var v = parseInt(t.value, 10);
    if (!Number.isInteger(v)) return;
    state.answers[t.name] = v;
    saveState();
    updateSurvey();
  }

  function seconds(ms) {
    return (Math.max(0, ms) / 1000).toFixed(3);
  }

  function onSurveySubmit(e) {
    e.preventDefault();
    if (!state || state.stage !== "survey") return;
    var missing = shown.filter(function (st) {
      return !Number.isInteger(state.answers[st.id]);
    });
    if (missing.length > 0) {
      var first = document.querySelector('input[name="' + missing[0].id + '"]');
      if (first) first.focus();
      return;
    }
    var now = Date.now();
    var answeredAt = new Date(now).toISOString();
    var cond = order[state.position];
    shown.forEach(function (st) {
      state.rows.push([
        String(state.participant),
        String(state.position + 1),
        cond.condition,
        st.id,
        st.construct,
        st.reverse ? "1" : "0",
        String(state.answers[st.id]),
        state.started_at,
        state.ended_at,
        answeredAt,
        seconds(state.ended_ms - state.started_ms),
        seconds(now - state.ended_ms),
      ]);
    });
    state.position += 1;
    state.answers = {};
    state.started_at = state.ended_at = null;
    state.started_ms = state.ended_ms = null;
    if (state.position >= order.length) {
      state.stage = "final";
      saveState();
      showFinal();
    } else {
      state.stage = "video";
      saveState();
      showVideo(false);
    }
  }

  // ---------------------------------------------------------------------------------------
  // The final page

  function csvText() {
    var lines = [HEADER.join(",")];
    (state ? state.rows : []).forEach(function (r) {
      lines.push(r.join(","));
    });
    return lines.join("\n") + "\n";
  }

  function fileName() {
    return "responses_P" + state.participant + ".csv";
  }

  function served() {
    return location.protocol === "http:" || location.protocol === "https:";
  }

  function saveStatus(text, kind) {
    var s = $("save-status");
    s.textContent = text;
    s.className = "status" + (kind ? " " + kind : "");
    s.dataset.state = kind || "pending";
  }

  function showFinal() {
    setProse($("thanks-text"), study.survey.thanks);
    $("download").textContent = "Download my answers (" + fileName() + ")";
    $("send-again").hidden = true;
    show("final");
    if (served()) {
      send();
    } else {
      saveStatus(
        "This copy of the study is not on a web server, so your answers cannot be sent from here. " +
          'Please press "Download my answers" and give the file ' +
          fileName() +
          " to the researcher.",
        "offline"
      );
    }
  }

  function sleep(ms) {
    return new Promise(function (resolve) {
      setTimeout(resolve, ms);
    });
  }

  // One try: {done, ok, error}. done: no point trying again (stored, or refused).
  function sendOnce(body) {
    var ctl = typeof AbortController === "function" ? new AbortController() : null;
    var timer = ctl
      ? setTimeout(function () {
          ctl.abort();
        }, SEND_TIMEOUT_MS)
      : null;
    return fetch("api/responses", {
      method: "POST",
      headers: { "Content-Type": "text/csv" },
      body: body,
      cache: "no-store",
      signal: ctl ? ctl.signal : undefined,
    })
      .then(function (res) {
        return res.text().then(function (text) {
          var reply = null;
          try {
            reply = JSON.parse(text);
          } catch (e) {
            reply = null;
          }
          if (res.status === 200 && reply && reply.ok === true) return { done: true, ok: true };
          var why = reply && reply.error ? reply.error : "the server answered " + res.status;
          // 4xx: the server refused these answers; sending them again changes nothing.
          return { done: res.status >= 400 && res.status < 500, ok: false, error: why };
        });
      })
      .catch(function (err) {
        return { done: false, ok: false, error: err && err.name === "AbortError" ? "no answer from the server" : "no connection to the server" };
      })
      .finally(function () {
        if (timer) clearTimeout(timer);
      });
  }

  var sending = false;

  function send() {
    if (sending) return;
    sending = true;
    $("send-again").hidden = true;
    saveStatus("Sending your answers…", "");
    var body = csvText();
    var i = 0;
    var last = "";
    function attempt() {
      if (i >= SEND_DELAYS_MS.length) return Promise.resolve({ ok: false, error: last });
      return sleep(SEND_DELAYS_MS[i++]).then(function () {
        return sendOnce(body).then(function (r) {
          if (r.ok || r.done) return r;
          last = r.error;
          return attempt();
        });
      });
    }
    attempt().then(function (r) {
      sending = false;
      if (r.ok) {
        saveStatus("Saved.", "ok");
        clearState();
      } else {
        saveStatus(
          "Your answers could not be sent (" +
            r.error +
            '). Please press "Download my answers" and give the file ' +
            fileName() +
            ' to the researcher, or press "Send again".',
          "failed"
        );
        $("send-again").hidden = false;
      }
    });
  }

  function download() {
    if (!state) return;
    var blob = new Blob([csvText()], { type: "text/csv" });
    var url = URL.createObjectURL(blob);
    var a = document.createElement("a");
    a.href = url;
    a.download = fileName();
    a.hidden = true;
    document.body.appendChild(a);
    a.click();
    setTimeout(function () {
      URL.revokeObjectURL(url);
      a.remove();
    }, 2000);
  }

  // ---------------------------------------------------------------------------------------
  // Start

  function wire() {
    $("consent-agree").addEventListener("click", function () {
      if (participantFromUrl) begin(participantFromUrl);
      else showParticipant();
    });
    $("consent-decline").addEventListener("click", function () {
      show("declined");
    });
    $("participant-form").addEventListener("submit", function (e) {
      e.preventDefault();
      var input = $("participant-input");
      var p = parseParticipant(input.value);
      if (!p) {
        $("participant-problem").textContent = "Please enter your participant number: a whole number, 1 or more.";
        input.setAttribute("aria-invalid", "true");
        input.focus();
        return;
      }
      input.removeAttribute("aria-invalid");
      $("participant-problem").textContent = "";
      begin(p);
    });
    $("instructions-continue").addEventListener("click", function () {
      state.stage = "video";
      saveState();
      showVideo(false);
    });
    $("play").addEventListener("click", function () {
      if (watch && !watch.ended) startPlaying();
    });
    $("survey-form").addEventListener("change", onSurveyChange);
    $("survey-form").addEventListener("submit", onSurveySubmit);
    $("send-again").addEventListener("click", send);
    $("download").addEventListener("click", download);
    // Keep the page from being left by accident mid-study.
    window.addEventListener("beforeunload", function (e) {
      if (state && state.stage !== "final" && state.stage !== "instructions" && !storage) {
        e.preventDefault();
        e.returnValue = "";
      }
    });
  }

  function init() {
    var problems = configProblems(window.VIRTUESIM_STUDY);
    if (problems.length > 0) {
      if (isObject(window.VIRTUESIM_STUDY)) {
        problems.unshift("The study's settings (study-config.js) are malformed:");
      }
      showError(problems);
      return;
    }
    study = window.VIRTUESIM_STUDY;
    shown = shownOrder(study.survey);
    studyId = hash(
      JSON.stringify([
        study.conditions.map(function (c) {
          return [c.condition, c.video_blake3 || c.video];
        }),
        study.orders,
        shown.map(function (s) {
          return s.id;
        }),
      ])
    );
    if (study.survey.title) document.title = study.survey.title;
    wire();
    // For the researcher's console and the browser tests.
    window.virtuesimStudy = {
      csv: csvText,
      state: function () {
        return state;
      },
      send: send,
    };

    var raw = new URLSearchParams(location.search).get("p");
    if (raw !== null) {
      participantFromUrl = parseParticipant(raw);
      if (!participantFromUrl) {
        urlProblem =
          'The link gives "' + raw + '" as the participant number, which is not a whole number of 1 or more. Please enter your number.';
        $("participant-input").value = "";
      } else {
        $("participant-input").value = String(participantFromUrl);
        order = orderOf(participantFromUrl);
        var saved = loadState(participantFromUrl);
        if (saved) return resume(saved, true);
      }
    } else if (storage) {
      var current = parseParticipant(storage.getItem(currentKey()) || "");
      if (current) {
        order = orderOf(current);
        var mine = loadState(current);
        if (mine && mine.stage !== "final") return resume(mine, true);
      }
    }
    showConsent();
  }

  try {
    init();
  } catch (e) {
    showError(["The page could not start: " + (e && e.message ? e.message : String(e))]);
  }
})();
