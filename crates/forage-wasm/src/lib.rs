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
