//! squatjump's own per-step code makes no heap allocation: a counting global allocator is read
//! at the boundaries between our work and rapier's pipeline step, over whole rollouts.
//!
//! The count is per thread: a rollout runs on the thread that steps it, and the test harness's
//! own threads (its main thread allocates when it first blocks waiting for the test, at a time
//! that depends on the machine's load) must not be counted against it.

#[path = "it/common/mod.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use squatjump::rollout::{ControlInput, Rollout, StepPhase};
use squatjump::{Model, Protocol, RolloutOptions, StopAt};

struct Counting;

thread_local! {
    // A const-initialised `Cell<usize>` has no destructor: reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn counted() {
    // `try_with`: an allocation during a thread's teardown finds no counter, and is not ours.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made so far on the calling thread.
fn count() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn our_per_step_code_allocates_nothing() {
    // One test function only: it reads the counter of its own thread.
    // Each scene with and without the body poses a report draws (their buffer is allocated
    // before the first step), and a lift (which also tracks the distance from standing every
    // step).
    let lift = Protocol::Lift(squatjump::rollout::Standing {
        angle_tol_rad: 0.087,
        height_tol_m: 0.02,
        stop: false,
    });
    let jump = Protocol::SquatJump(StopAt::Landing);
    // The last three: with tendons and a falling activation (docs/model.md §18), and the
    // last a jump driven by a user's controller (the generators' torques scaled by 0.9).
    let shipped = common::SHIPPED.len();
    for (i, (name, poses, protocol)) in common::SHIPPED
        .into_iter()
        .flat_map(|n| [(n, false, jump), (n, true, jump)])
        .chain([("sj_50kg.ron", false, lift)])
        .chain([
            ("sj_bw.ron", false, jump),
            ("sj_50kg.ron", false, lift),
            ("sj_bw.ron", true, jump),
        ])
        // Then on the Hunt–Crossley contact, whose forces squatjump computes and applies.
        .chain([("sj_bw.ron", false, jump), ("sj_50kg.ron", false, lift)])
        .enumerate()
    {
        let hunt_crossley = i > 2 * shipped + 3;
        let contact = if hunt_crossley {
            "hunt-crossley"
        } else {
            "rigid"
        };
        let mut sc = common::scene(name, &[squatjump::Override::Contact(contact.into())]);
        if i > 2 * shipped && !hunt_crossley {
            sc.tendons = Some(squatjump::scene::DEFAULT_TENDONS);
            sc.activation.fall = Some(squatjump::scene::DEFAULT_FALL);
        }
        let controlled = i == 2 * shipped + 3;
        let mut controller = |c: &ControlInput| c.drive_torques.map(|t| 0.9 * t);
        let model = Model::build(&sc);
        let mut r = Rollout::new(
            &model,
            RolloutOptions {
                protocol,
                ..RolloutOptions::default()
            },
        );
        if poses {
            r = r.record_poses();
        }
        let (mut ours, mut apply, mut rapier, mut steps) = (0usize, 0usize, 0usize, 0usize);
        let mut toe_off_event = 0usize;
        loop {
            let mut marks = [0usize; 5];
            let start = count();
            let probe = |phase| match phase {
                StepPhase::ApplyTorques => marks[0] = count(),
                StepPhase::PhysicsStart => marks[1] = count(),
                StepPhase::PhysicsEnd => marks[2] = count(),
                StepPhase::ReleaseStart => marks[3] = count(),
                StepPhase::ReleaseEnd => marks[4] = count(),
            };
            let more = if controlled {
                r.step_with_probed(&mut controller, probe)
            } else {
                r.step_probed(probe)
            };
            let end = count();
            if marks[0] == 0 {
                break; // the rollout had already ended: no step was taken
            }
            // At toe-off rapier records the released slot and the toe links' new iteration
            // counts on its lists of modified joints and bodies.
            let release = marks[4] - marks[3];
            toe_off_event += release;
            ours += (marks[0] - start) + (end - marks[2]) - release;
            apply += marks[1] - marks[0];
            rapier += marks[2] - marks[1];
            steps += 1;
            if !more {
                break;
            }
        }
        let expected_poses = if poses { r.record().len() } else { 0 };
        assert_eq!(r.poses().len(), expected_poses, "{name}: one pose per row");
        println!(
            "{name} (poses {poses}, {protocol:?}, controller {controlled}): {steps} steps; squatjump's own code {ours} allocations; rapier: {:.2} per \
             step in its pipeline step, {:.2} per step recording the bodies we put torques on, \
             {toe_off_event} at toe-off",
            rapier as f64 / steps as f64,
            apply as f64 / steps as f64
        );
        assert!(steps > 500, "{name}: {steps} steps");
        assert_eq!(
            ours, 0,
            "{name}: squatjump allocated {ours} times in {steps} steps"
        );
        // A handful, once: the release is a one-off event, not part of every step.
        assert!(
            toe_off_event <= 4,
            "{name}: {toe_off_event} allocations at toe-off"
        );
        // Handing torques to rapier costs at most its one modified-body list per step: a
        // list of 4 bodies, one allocation; with the Hunt–Crossley contact's forces on the
        // foot and the 5 toe links as well, 10 bodies, which it grows to in 3.
        let per_step = if hunt_crossley { 3 } else { 1 };
        assert!(
            apply <= per_step * steps,
            "{name}: {apply} allocations applying torques and contact forces"
        );
    }
}
