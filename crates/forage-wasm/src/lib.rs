//! forage as a WebAssembly module, for a page or a script (node): a plain C ABI, so that the
//! module needs no generated glue. Strings cross as (pointer, length) in the module's own
//! memory: the caller asks `forage_alloc` for room, writes UTF-8 into it, calls, then reads the
//! answer at `forage_result_ptr` for `forage_result_len` bytes and gives its room back with
//! `forage_dealloc`.
//!
//! `forage_measures` runs one run of one variant of a scenario and answers with the rows of
//! `timeseries.csv` for it, header first: the bytes `forage run` writes for that variant and
//! run, since both come from the library's `experiment::table::csv`. An invalid scenario
//! answers with the library's message, as the command line prints it.
//!
//! The live lab's exports (`forage_lab_*`, over [`lab`]) set up runs from scenario text, step
//! them, expose their robots as typed arrays over the module's memory, and change their demand
//! while they run; `forage_check` checks a file as the command line does.

pub mod lab;

use std::cell::RefCell;

use forage::experiment::table::csv;
use forage::policy::BuiltinPolicy;
use forage::rng::RunSeed;
use forage::{config, simulate};

thread_local! {
    /// The last answer, kept until the next call.
    static RESULT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Room for `len` bytes in the module's memory, for the caller to write into.
#[unsafe(no_mangle)]
pub extern "C" fn forage_alloc(len: usize) -> *mut u8 {
    let mut room = Vec::<u8>::with_capacity(len.max(1));
    let ptr = room.as_mut_ptr();
    std::mem::forget(room);
    ptr
}

/// Gives back room that `forage_alloc(len)` gave.
///
/// # Safety
/// `ptr` and `len` must be those of one earlier `forage_alloc`, not given back before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn forage_dealloc(ptr: *mut u8, len: usize) {
    // SAFETY: the caller's guarantee: this is the allocation `forage_alloc` made for `len`.
    drop(unsafe { Vec::from_raw_parts(ptr, 0, len.max(1)) });
}

/// Where the last answer starts in the module's memory.
#[unsafe(no_mangle)]
pub extern "C" fn forage_result_ptr() -> *const u8 {
    RESULT.with_borrow(|r| r.as_ptr())
}

/// The last answer's length in bytes.
#[unsafe(no_mangle)]
pub extern "C" fn forage_result_len() -> usize {
    RESULT.with_borrow(Vec::len)
}

/// Runs run `run` (the `run` column of `timeseries.csv`, counted from 0) of variant
/// `variant_idx` of the scenario whose TOML text is the `len` bytes at `text`, and answers with
/// its `timeseries.csv` rows, header first: 0 when it ran, 1 when the answer is an error message.
///
/// # Safety
/// `text` must point to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn forage_measures(text: *const u8, len: usize, variant_idx: u32, run: u32) -> u32 {
    // SAFETY: the caller's guarantee.
    let bytes = unsafe { std::slice::from_raw_parts(text, len) };
    let (code, answer) = match measures(bytes, variant_idx as usize, u64::from(run)) {
        Ok(rows) => (0, rows),
        Err(message) => (1, message),
    };
    RESULT.with_borrow_mut(|r| *r = answer.into_bytes());
    code
}

/// Keeps `answer` as the last answer and gives the code: 0 for an answer, 1 for an error message.
fn answer(result: Result<String, String>) -> u32 {
    let (code, text) = match result {
        Ok(text) => (0, text),
        Err(message) => (1, message),
    };
    RESULT.with_borrow_mut(|r| *r = text.into_bytes());
    code
}

/// The `len` bytes at `ptr` as text, or what is wrong (`origin` names them).
///
/// # Safety
/// `ptr` must point to `len` readable bytes.
unsafe fn text_at<'t>(ptr: *const u8, len: usize, origin: &str) -> Result<&'t str, String> {
    // SAFETY: the caller's guarantee.
    let bytes = unsafe { std::slice::from_raw_parts(ptr, len) };
    std::str::from_utf8(bytes).map_err(|e| format!("{origin}: not UTF-8: {e}"))
}

/// Checks the scenario file whose bytes are the `len` at `bytes` as `forage run` does, naming it
/// `origin` (the `origin_len` bytes at `origin`, the file's name) in the message: 0 and its
/// resolved TOML (`forage show`'s), or 1 and the message the command line prints after
/// `error: `.
///
/// # Safety
/// Both pointers must point to their lengths of readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn forage_check(bytes: *const u8, len: usize, origin: *const u8, origin_len: usize) -> u32 {
    // SAFETY: the caller's guarantee.
    let (bytes, origin) =
        unsafe { (std::slice::from_raw_parts(bytes, len), std::slice::from_raw_parts(origin, origin_len)) };
    answer(lab::check(bytes, &String::from_utf8_lossy(origin)))
}

/// Sets up a lab session: run `run` of variant `variant_idx` of the scenario whose TOML text is
/// the `len` bytes at `text`. Answers its handle, or 0 with the error message as the last answer.
///
/// # Safety
/// `text` must point to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn forage_lab_new(text: *const u8, len: usize, variant_idx: u32, run: u32) -> u32 {
    // SAFETY: the caller's guarantee.
    let made = unsafe { text_at(text, len, "scenario.toml") }
        .and_then(|t| lab::new_session(t, "scenario.toml", variant_idx as usize, u64::from(run)));
    match made {
        Ok(handle) => handle,
        Err(message) => {
            answer(Err(message));
            0
        }
    }
}

/// Frees lab session `handle`.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_free(handle: u32) {
    lab::free_session(handle);
}

/// Steps lab session `handle` up to `n` times (never past its run's end) and answers its steps
/// done (−1 for no session).
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_step(handle: u32, n: u32) -> f64 {
    lab::step(handle, n).map_or(-1.0, |s| s as f64)
}

/// Refreshes lab session `handle`'s views and answers its number of robots (−1 for no session);
/// `forage_lab_pucks_present` then gives the present pucks in the puck view.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_view(handle: u32) -> i32 {
    match lab::view(handle) {
        Some((robots, pucks)) => {
            PUCKS_PRESENT.set(pucks as u32);
            robots as i32
        }
        None => -1,
    }
}

thread_local! {
    /// The present pucks of the last `forage_lab_view`.
    static PUCKS_PRESENT: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

/// The present pucks in the puck view of the last `forage_lab_view`.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_pucks_present() -> u32 {
    PUCKS_PRESENT.get()
}

/// The address of lab session `handle`'s view `which`: 0 positions (f32 x, y), 1 headings (f32
/// radians), 2 tasks (u8), 3 behaviours (u8), 4 present pucks (f32 x, y, task), 5 counters (f64,
/// `lab::Counter`), 6 statuses (u8: 0 active, 1 failed, 2 removed, 3 not added yet); 0 for no
/// session.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_view_ptr(handle: u32, which: u32) -> usize {
    lab::views(handle).get(which as usize).copied().unwrap_or(0)
}

/// Sets lab session `handle`'s demand from the next step to the `n` shares (f64) at `shares`:
/// 0, or 1 with the reason as the last answer.
///
/// # Safety
/// `shares` must point to `n` readable, aligned f64.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn forage_lab_set_demand(handle: u32, shares: *const f64, n: usize) -> u32 {
    // SAFETY: the caller's guarantee.
    let shares = unsafe { std::slice::from_raw_parts(shares, n) };
    answer(lab::set_demand(handle, shares).map(|()| String::new()))
}

/// Sets lab session `handle`'s turn and heading noise (degrees) and observation period (steps)
/// from the next step, each left as it is when not finite (negative for the period): 0, or 1
/// with the reason as the last answer.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_set_robot(
    handle: u32,
    turn_noise_sd_deg: f64,
    heading_noise_sd_deg: f64,
    vision_period_steps: f64,
) -> u32 {
    answer(lab::set_robot(handle, turn_noise_sd_deg, heading_noise_sd_deg, vision_period_steps).map(|()| String::new()))
}

/// Robot `robot_idx` of lab session `handle` for the inspector as JSON, the last answer: 0, or
/// 1 and what is wrong.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_robot(handle: u32, robot_idx: u32) -> u32 {
    answer(lab::robot(handle, robot_idx as usize))
}

/// Lab session `handle`'s demand schedule as `[[phase]]` tables, the last answer: 0, or 1.
#[unsafe(no_mangle)]
pub extern "C" fn forage_lab_phases(handle: u32) -> u32 {
    answer(lab::phases(handle))
}

/// The rows of `forage_measures`, or what is wrong.
pub fn measures(text: &[u8], variant_idx: usize, run: u64) -> Result<String, String> {
    let text = std::str::from_utf8(text).map_err(|e| format!("scenario.toml: not UTF-8: {e}"))?;
    let scenario = config::parse(text, "scenario.toml").map_err(|e| e.to_string())?;
    let variant = scenario
        .variants
        .get(variant_idx)
        .ok_or_else(|| format!("variant {variant_idx} does not exist; the scenario has {}", scenario.variants.len()))?;
    let runs = scenario.first_run..scenario.first_run + scenario.runs;
    if !runs.contains(&run) {
        return Err(format!("run {run} is not one of this scenario's runs, {} to {}", runs.start, runs.end - 1));
    }
    let result =
        simulate(&scenario, variant, &BuiltinPolicy::for_variant(variant), RunSeed::for_run(scenario.seed, run));
    let mut out = csv::timeseries_header(&scenario);
    csv::push_timeseries_rows(&mut out, &scenario, variant_idx, (run - scenario.first_run) as usize, &result);
    Ok(out)
}
