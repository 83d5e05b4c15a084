//! Host side of the embedded check: runs every loop-core case on the build
//! machine and prints the same `RESULT` lines as the firmware.

#![forbid(unsafe_code)]

use loop_core::{
    Case, Supervision, Visit, VisitRetune, for_each_case, for_each_retune_case, result_line, run,
    run_retuned,
};
use smc_core::Controller;

struct Printer;

impl Visit for Printer {
    fn visit<C: Controller<f32> + Supervision>(&mut self, case: &Case, mut ctrl: C) {
        let r = run(&mut ctrl, case.count_fault);
        println!("{}", result_line(case.name, &r).as_str());
    }
}

impl VisitRetune for Printer {
    fn visit_retune<C: Controller<f32>, F: Fn(&mut C, usize) -> bool>(
        &mut self,
        case: &Case,
        mut ctrl: C,
        retune: F,
    ) {
        let r = run_retuned(&mut ctrl, retune);
        println!("{}", result_line(case.name, &r).as_str());
    }
}

fn main() {
    for_each_case(&mut Printer);
    for_each_retune_case(&mut Printer);
}
