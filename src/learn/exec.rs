//! Learners in any language: the JSON-lines protocol (version 2) over a child process's stdin and
//! stdout (`--learner exec:CMD ARGS…`, no shell). One process per epoch; graspbench writes
//! one JSON object per line and reads exactly one line back for each, except `end`. The
//! protocol, with a worked transcript, is in `docs/PROTOCOL.md`.
//!
//! A reader thread turns the child's stdout into a channel of lines, so every wait for an
//! answer is a `recv_timeout` (no async runtime). It sends the complete lines of each read
//! together, so an extra line written with an answer is caught with that answer. Anything the child does wrong (invalid
//! JSON, a missing field, an action outside the space, an extra line, a crash, an early exit,
//! no answer in time) is a [`LearnerError`] naming the op and quoting the offending line; the
//! child is killed when the learner is dropped, which the protocol does on any failure.

use super::checks::{check_action, check_probability, LearnerError};
use super::context::{HostSettings, LearnerContext};
use super::fields::{action_spec, encode_percept, percept_spec, scalar_fields, v1_refusal, values_len, Field};
use super::sandbox::{sandbox, Isolation};
use super::{Action, ActionSpace, HostedSchedule, Learner, Outcome, Percept, Role};
use crate::seed::ExpRng;
use serde_json::{json, Map, Value};
use std::fs::File;
use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::time::{Duration, Instant};

/// The protocol version sent in `hello` (2: `hello` carries an opaque `nonce` in place of
/// the master seed and the epoch, which an isolated child is no longer told, and the
/// `percept_spec` and `action_spec`; a learner that answers `"protocol": 2` gets percepts
/// by field, arrays as base64 of float32; one that does not gets flat arrays of numbers, as
/// in version 1, on tasks whose percepts are all numbers).
pub const PROTOCOL_VERSION: u32 = 2;

pub use super::child_env::{thread_environment, THREAD_VARIABLES};

/// How long a child that closed its stdout may take to exit before it is killed.
const EXIT_GRACE: Duration = Duration::from_secs(5);

/// A learner in a child process.
pub struct ExecLearner {
    name: String,
    schedule: HostedSchedule,
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<Vec<String>>,
    timeout: Duration,
    space: ActionSpace,
    /// The op whose answer was read last (an extra line is blamed on it).
    last_op: &'static str,
    observed: usize,
    propensity: Option<f64>,
    /// The child's fresh working folder (isolated children), deleted with the learner.
    _home: Option<tempfile::TempDir>,
    /// Whether `hello` may tell the child the seed and the epoch (not isolated).
    reveal: bool,
    /// The percept's fields, as told in `hello`.
    fields: Vec<Field>,
    /// The protocol the learner answered `hello` with (1 without a `protocol` field).
    version: u32,
}

impl ExecLearner {
    /// Starts `argv` for one epoch and exchanges `hello`. Its stderr goes to a file in
    /// `settings.stderr_dir` named after `key` and the epoch (discarded without a folder).
    pub fn spawn(argv: &[String], ctx: &LearnerContext, settings: &HostSettings, key: &str) -> Result<Self, LearnerError> {
        let program = argv.first().ok_or_else(|| LearnerError::spec(key, "exec: needs a command"))?;
        let stderr = match &settings.stderr_dir {
            Some(dir) => Stdio::from(stderr_file(dir, key, ctx.epoch)?),
            None => Stdio::null(),
        };
        let threads = thread_environment(settings.child_threads, |v| std::env::var_os(v));
        let mut command = Command::new(program);
        command.args(&argv[1..]);
        let home = match settings.isolation {
            Isolation::Sandboxed => {
                let home = tempfile::Builder::new()
                    .prefix("graspbench-learner-")
                    .tempdir()
                    .map_err(|e| LearnerError::call("hello", format!("cannot create the learner's working folder: {e}")))?;
                sandbox(&mut command, argv, home.path(), &settings.protected, &threads);
                Some(home)
            }
            Isolation::None => {
                command.envs(threads);
                None
            }
        };
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .spawn()
            .map_err(|e| LearnerError::call("hello", format!("cannot start '{program}': {e}")))?;
        let stdin = child.stdin.take();
        let stdout = child.stdout.take().ok_or_else(|| LearnerError::call("hello", "the child has no stdout"))?;
        let lines = read_lines(stdout);
        let mut learner = ExecLearner {
            name: String::new(),
            schedule: HostedSchedule::new(vec![Role::Learn]),
            child,
            stdin,
            lines,
            timeout: settings.timeout,
            space: ctx.space.clone(),
            last_op: "hello",
            observed: 0,
            propensity: None,
            reveal: home.is_none(),
            _home: home,
            fields: if ctx.percept_fields.is_empty() { scalar_fields(ctx.percept_names) } else { ctx.percept_fields.to_vec() },
            version: 1,
        };
        learner.hello(ctx)?;
        if let Some(fixed) = &settings.schedule {
            learner.schedule = HostedSchedule::new(fixed.clone());
        }
        Ok(learner)
    }

    /// Sends `hello` and reads the learner's name and schedule.
    fn hello(&mut self, ctx: &LearnerContext) -> Result<(), LearnerError> {
        let mut message = json!({
            "op": "hello", "protocol": PROTOCOL_VERSION, "task": ctx.task, "nonce": ctx.nonce,
            "percept_names": ctx.percept_names, "action_names": self.space.names,
            "action_low": self.space.low, "action_high": self.space.high,
            "percept_spec": percept_spec(&self.fields), "action_spec": action_spec(&self.space),
        });
        if self.reveal {
            // Not isolated (`--learner-isolation none`, a development aid): the old fields too.
            message["seed"] = json!(ctx.seed);
            message["epoch"] = json!(ctx.epoch);
        }
        let (answer, line) = self.request("hello", &message)?;
        self.name = match answer.get("name") {
            Some(Value::String(name)) => name.clone(),
            Some(_) => return Err(LearnerError::call_with_text("hello", "`name` is not a string", &line)),
            None => return Err(LearnerError::call_with_text("hello", "missing field `name`", &line)),
        };
        if let Some(schedule) = answer.get("schedule") {
            self.schedule =
                HostedSchedule::new(parse_schedule(schedule).map_err(|reason| LearnerError::call_with_text("hello", reason, &line))?);
        }
        self.version = match answer.get("protocol") {
            None | Some(Value::Null) => 1,
            Some(v) => match v.as_u64() {
                Some(n @ 1..=2) => n as u32,
                _ => return Err(LearnerError::call_with_text("hello", format!("`protocol` is {v}; graspbench speaks 1 and 2"), &line)),
            },
        };
        if self.version < 2 {
            if let Some(reason) = v1_refusal(&self.fields) {
                return Err(LearnerError::call_with_text("hello", reason, &line));
            }
        }
        Ok(())
    }

    /// A percept as the learner's protocol sends it: by field (protocol 2) or as one array
    /// of numbers (protocol 1).
    fn percept_json(&self, percept: &Percept) -> Value {
        if self.version >= 2 && values_len(&self.fields) == percept.0.len() {
            encode_percept(&self.fields, &percept.0)
        } else {
            json!(percept.0)
        }
    }

    /// Writes `message` as one line and reads one line back: the answer as a JSON object
    /// (which is not an `{"error": …}`) and its raw text.
    fn request(&mut self, op: &'static str, message: &Value) -> Result<(Map<String, Value>, String), LearnerError> {
        self.refuse_extra_lines()?;
        self.send(op, message)?;
        let mut batch = match self.lines.recv_timeout(self.timeout) {
            Ok(batch) => batch.into_iter(),
            Err(RecvTimeoutError::Timeout) => {
                return Err(LearnerError::call(op, format!("no answer within {} s", self.timeout.as_secs_f64())));
            }
            Err(RecvTimeoutError::Disconnected) => return Err(self.gone(op)),
        };
        let line = batch.next().unwrap_or_default();
        if let Some(extra) = batch.next() {
            return Err(LearnerError::call_with_text(op, "an extra line on stdout after the answer", &extra));
        }
        self.last_op = op;
        let answer = parse_answer(&line).map_err(|reason| LearnerError::call_with_text(op, reason, &line))?;
        Ok((answer, line))
    }

    /// Fails if the child wrote a line nobody asked for since the last answer.
    fn refuse_extra_lines(&mut self) -> Result<(), LearnerError> {
        match self.lines.try_recv() {
            Ok(batch) => Err(LearnerError::call_with_text(
                self.last_op,
                "an extra line on stdout after the answer",
                batch.first().map_or("", String::as_str),
            )),
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => Ok(()),
        }
    }

    /// Writes one line to the child's stdin.
    fn send(&mut self, op: &'static str, message: &Value) -> Result<(), LearnerError> {
        let mut line = message.to_string();
        line.push('\n');
        let written = match self.stdin.as_mut() {
            Some(stdin) => stdin.write_all(line.as_bytes()).and_then(|()| stdin.flush()),
            None => Err(std::io::Error::new(std::io::ErrorKind::BrokenPipe, "stdin closed")),
        };
        written.map_err(|_| self.gone(op))
    }

    /// The error for a child that closed its stdout (or stdin) before answering `op`: an
    /// early exit (status 0) or a crash.
    fn gone(&mut self, op: &str) -> LearnerError {
        match self.wait_exit(EXIT_GRACE) {
            Some(status) if status.success() => LearnerError::call(op, format!("the learner exited before answering ({status})")),
            Some(status) => LearnerError::call(op, format!("the learner crashed ({status})")),
            None => LearnerError::call(op, "the learner closed its stdout before answering"),
        }
    }

    /// Waits up to `limit` for the child to exit.
    fn wait_exit(&mut self, limit: Duration) -> Option<std::process::ExitStatus> {
        let start = Instant::now();
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) => return Some(status),
                Ok(None) if start.elapsed() < limit => std::thread::sleep(Duration::from_millis(2)),
                _ => return None,
            }
        }
    }

    /// Sends `op` with the percept (and the action, for predict) and reads an action back.
    fn ask_action(&mut self, op: &'static str, message: &Value) -> Result<Action, LearnerError> {
        let (answer, line) = self.request(op, message)?;
        let action = answer_action(&answer, &self.space).map_err(|reason| LearnerError::call_with_text(op, reason, &line))?;
        self.propensity = answer_propensity(&answer).map_err(|reason| LearnerError::call_with_text(op, reason, &line))?;
        Ok(action)
    }
}

/// Creates the stderr log of one epoch of the learner `key` in `dir`.
fn stderr_file(dir: &Path, key: &str, epoch: u32) -> Result<File, LearnerError> {
    let slug: String = key.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).take(60).collect();
    let path = dir.join(format!("{slug}-epoch{epoch}.stderr.log"));
    std::fs::create_dir_all(dir)
        .and_then(|()| File::create(&path))
        .map_err(|e| LearnerError::call("hello", format!("cannot create the stderr log {}: {e}", path.display())))
}

/// Forwards the lines of `stdout` to a channel from a thread of their own, the complete
/// lines of each read together (a last line without a newline is sent at the end); the
/// channel disconnects when the child closes its stdout.
fn read_lines(mut stdout: std::process::ChildStdout) -> Receiver<Vec<String>> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut pending: Vec<u8> = Vec::new();
        let mut chunk = [0u8; 8192];
        loop {
            let n = match stdout.read(&mut chunk) {
                Ok(0) | Err(_) => break,
                Ok(n) => n,
            };
            pending.extend_from_slice(&chunk[..n]);
            let Some(end) = pending.iter().rposition(|&b| b == b'\n') else { continue };
            let complete: Vec<u8> = pending.drain(..=end).collect();
            let lines = String::from_utf8_lossy(&complete).lines().map(String::from).collect();
            if tx.send(lines).is_err() {
                return;
            }
        }
        if !pending.is_empty() {
            let _ = tx.send(vec![String::from_utf8_lossy(&pending).into_owned()]);
        }
    });
    rx
}

/// One line of the learner's output as a JSON object; `{"error": …}` is an error.
fn parse_answer(line: &str) -> Result<Map<String, Value>, String> {
    let value: Value = serde_json::from_str(line.trim_end()).map_err(|e| {
        if ["NaN", "Infinity"].iter().any(|w| line.contains(w)) {
            "invalid JSON (NaN and Infinity are not JSON numbers)".to_string()
        } else {
            format!("invalid JSON ({e})")
        }
    })?;
    let Value::Object(map) = value else { return Err("the answer is not a JSON object".into()) };
    match map.get("error") {
        // On one line: the message is quoted into graspbench's own one-line error.
        Some(Value::String(message)) => Err(format!("the learner reported an error: {}", super::excerpt(message))),
        Some(other) => Err(format!("the learner reported an error: {other}")),
        None => Ok(map),
    }
}

/// The `schedule` of a `hello` answer.
fn parse_schedule(value: &Value) -> Result<Vec<Role>, String> {
    let Value::Array(items) = value else { return Err("`schedule` is not an array of roles".into()) };
    let roles = items
        .iter()
        .map(|item| {
            item.as_str()
                .and_then(Role::from_key)
                .ok_or_else(|| format!("`schedule` holds {item}, not one of \"learn\", \"explore\", \"test\""))
        })
        .collect::<Result<Vec<Role>, String>>()?;
    if roles.is_empty() {
        return Err("`schedule` is empty".into());
    }
    Ok(roles)
}

/// The `action` of a `select` or `exploit` answer, checked against the space.
fn answer_action(answer: &Map<String, Value>, space: &ActionSpace) -> Result<Action, String> {
    let value = answer.get("action").ok_or("missing field `action`")?;
    let values = value
        .as_array()
        .and_then(|items| items.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
        .ok_or("`action` is not an array of numbers")?;
    let action = Action(values);
    check_action(space, &action)?;
    Ok(action)
}

/// The optional `propensity` of a `select` or `exploit` answer.
fn answer_propensity(answer: &Map<String, Value>) -> Result<Option<f64>, String> {
    match answer.get("propensity") {
        None | Some(Value::Null) => Ok(None),
        Some(v) => match v.as_f64() {
            Some(p) if p.is_finite() && p >= 0.0 => Ok(Some(p)),
            _ => Err(format!("`propensity` is {v}, not a finite number ≥ 0")),
        },
    }
}

impl ExecLearner {
    /// Sends `observe` (with `quality` where given) and reads its empty answer.
    fn send_observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: Option<f64>) -> Result<(), LearnerError> {
        let mut message =
            json!({"op": "observe", "percept": self.percept_json(percept), "action": action.0, "success": outcome_json(outcome)});
        if let Some(q) = quality {
            message["quality"] = json!(q);
        }
        self.request("observe", &message)?;
        self.observed += 1;
        Ok(())
    }
}

fn outcome_json(outcome: Outcome) -> bool {
    outcome.is_success()
}

impl Learner for ExecLearner {
    fn name(&self) -> &str {
        &self.name
    }

    fn schedule(&self) -> &[Role] {
        self.schedule.roles()
    }

    fn select(&mut self, percept: &Percept, _space: &ActionSpace, _rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let role = self.schedule.next_select().key();
        self.ask_action("select", &json!({"op": "select", "role": role, "percept": self.percept_json(percept)}))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        self.send_observe(percept, action, outcome, None)
    }

    /// Protocol 2 adds the grasp's `quality` to `observe`; a version-1 learner gets the
    /// message it always got.
    fn observe_graded(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: f64) -> Result<(), LearnerError> {
        let quality = (self.version >= 2).then_some(quality);
        self.send_observe(percept, action, outcome, quality)
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        let message = json!({"op": "predict", "percept": self.percept_json(percept), "action": action.0});
        let (answer, line) = self.request("predict", &message)?;
        let p = answer.get("p").ok_or_else(|| LearnerError::call_with_text("predict", "missing field `p`", &line))?;
        let p = p.as_f64().ok_or_else(|| LearnerError::call_with_text("predict", "`p` is not a number", &line))?;
        check_probability(p).map_err(|reason| LearnerError::call_with_text("predict", reason, &line))?;
        Ok(p)
    }

    fn exploit(&mut self, percept: &Percept, _space: &ActionSpace, _rng: &mut ExpRng) -> Result<Action, LearnerError> {
        self.ask_action("exploit", &json!({"op": "exploit", "percept": self.percept_json(percept)}))
    }

    fn propensity(&self) -> Option<f64> {
        self.propensity
    }

    fn n_observed(&self) -> usize {
        self.observed
    }

    /// Sends `end`, closes stdin and waits for the child to exit; a line written after `end`
    /// (or an extra line before it) is an error.
    fn end(&mut self) -> Result<(), LearnerError> {
        self.refuse_extra_lines()?;
        self.send("end", &json!({"op": "end"}))?;
        self.stdin = None;
        match self.lines.recv_timeout(self.timeout) {
            Ok(batch) => {
                let line = batch.first().map_or("", String::as_str);
                return Err(LearnerError::call_with_text("end", "a line on stdout after end, which takes no answer", line));
            }
            Err(RecvTimeoutError::Timeout) => {
                return Err(LearnerError::call("end", format!("did not exit within {} s", self.timeout.as_secs_f64())));
            }
            Err(RecvTimeoutError::Disconnected) => {}
        }
        self.wait_exit(EXIT_GRACE);
        Ok(())
    }
}

impl Drop for ExecLearner {
    /// Kills the child if it still runs (a failed epoch) and reaps it.
    fn drop(&mut self) {
        self.stdin = None;
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

/// The protocol's parsers under fuzzed lines (bounded by case count).
#[cfg(test)]
#[path = "exec_fuzz.rs"]
mod fuzz;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn children_get_one_thread_per_maths_library_unless_the_user_chose() {
        let unset = |_: &str| None;
        let all = thread_environment(Some(1), unset);
        assert_eq!(all.len(), THREAD_VARIABLES.len());
        assert!(all.iter().all(|(_, v)| v == "1"));
        let user = |v: &str| (v == "OMP_NUM_THREADS").then(|| std::ffi::OsString::from("4"));
        let rest = thread_environment(Some(2), user);
        assert!(!rest.iter().any(|(k, _)| *k == "OMP_NUM_THREADS"), "the user's choice is kept");
        assert!(rest.contains(&("MKL_NUM_THREADS", "2".to_string())));
        assert!(thread_environment(None, unset).is_empty());
    }

    #[test]
    fn answers_are_parsed_strictly() {
        let space = ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 90.0)]);
        let ok = parse_answer(r#"{"action":[1,2],"extra":true}"#).unwrap();
        assert_eq!(answer_action(&ok, &space), Ok(Action(vec![1.0, 2.0])));
        assert_eq!(parse_answer("{nope").unwrap_err(), "invalid JSON (key must be a string at line 1 column 2)");
        assert_eq!(parse_answer(r#"{"action":[NaN,1]}"#).unwrap_err(), "invalid JSON (NaN and Infinity are not JSON numbers)");
        assert_eq!(parse_answer(r#"{"error":"no model"}"#).unwrap_err(), "the learner reported an error: no model");
        assert_eq!(parse_answer("[1]").unwrap_err(), "the answer is not a JSON object");
        assert_eq!(answer_action(&parse_answer("{}").unwrap(), &space).unwrap_err(), "missing field `action`");
        assert_eq!(
            answer_action(&parse_answer(r#"{"action":[1,null]}"#).unwrap(), &space).unwrap_err(),
            "`action` is not an array of numbers"
        );
        assert_eq!(parse_schedule(&json!(["explore", "test"])), Ok(vec![Role::Explore, Role::Test]));
        assert_eq!(
            parse_schedule(&json!(["learn", "greedy"])).unwrap_err(),
            "`schedule` holds \"greedy\", not one of \"learn\", \"explore\", \"test\""
        );
        assert_eq!(
            answer_propensity(&parse_answer(r#"{"propensity":-1}"#).unwrap()).unwrap_err(),
            "`propensity` is -1, not a finite number ≥ 0"
        );
    }
}
