//! The right-hand side allocates nothing: publish + derivative of bodies with every feature
//! (current profile, waves, ports, a force command) and the allocator, under a counting
//! global allocator.
#![allow(unsafe_code)]

use nalgebra::Vector3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use undertow_body::spec::{build_in, BodySpec};
use undertow_body::{presets, Allocator, Vector6};
use undertow_core::{Component, Env, PortId, Ports};
use undertow_core::{Current, Water};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn derivative_and_publish_allocate_nothing() {
    let env = Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1025.0,
            current: Current::Profile(vec![
                (-100.0, Vector3::new(0.1, 0.0, 0.0)),
                (0.0, Vector3::new(0.5, 0.2, 0.0)),
            ]),
        }),
    };
    let specs = [
        r#"Body(name: "supply", model: Preset("supply"),
                command: Piecewise([(t: 0.0, values: [0, 0, 0, 0, 100, 100]), (t: 30.0, values: [50, 50, 50, 50, 50, 50])]),
                waves: Some(Jonswap(hs: 2.5, tp: 9.0, direction: 2.0, components: 80, seed: 3)))"#,
        r#"Body(name: "otter", model: Preset("otter"), command: Constant([100, 80]))"#,
        r#"Body(name: "rov", model: Preset("bluerov2_heavy"), pose: (position: (0, 0, -30)),
                command: Force([(t: 0.0, force: (20, 5, -10), moment: (0, 0, 1))]))"#,
    ];
    let mut bodies: Vec<_> = specs
        .iter()
        .map(|s| build_in(&ron::from_str::<BodySpec>(s).unwrap(), &env).unwrap())
        .collect();
    let mut ports = Ports::new(6);
    for (i, b) in bodies.iter_mut().enumerate() {
        b.add_port(Vector3::new(0.3, -0.1, 0.2), PortId(2 * i as u32));
        b.add_port(Vector3::new(-0.2, 0.1, -0.1), PortId(2 * i as u32 + 1));
    }
    let states: Vec<Vec<f64>> = bodies
        .iter()
        .map(|b| {
            let mut y = vec![0.0; b.state_len()];
            b.initial_state(&mut y);
            y[7] = 0.4;
            y[12] = 0.05;
            y
        })
        .collect();
    let mut dydt: Vec<Vec<f64>> = states.iter().map(|y| vec![0.0; y.len()]).collect();
    let p = presets::bluerov2_heavy();
    let mut alloc = Allocator::new(&p.thrusters, None).unwrap();
    let mut thrust = vec![0.0; p.thrusters.len()];
    ports.force_w[1] = Vector3::new(0.0, 0.0, -1000.0);
    ports.force_w[5] = Vector3::new(5.0, 0.0, -10.0);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut checksum = 0.0;
    for k in 0..200 {
        let t = 0.1 * k as f64;
        for ((b, y), d) in bodies.iter_mut().zip(&states).zip(dydt.iter_mut()) {
            b.publish(t, &env, y, &mut ports);
            b.derivative(t, &env, y, &mut ports, d).unwrap();
            b.accepted_step(t, y, &ports);
            checksum += d[7];
        }
        let res = alloc.allocate(
            &Vector6::new(10.0 + t, 0.0, 500.0 * (k % 2) as f64, 0.0, 0.0, 1.0),
            &mut thrust,
        );
        checksum += res.achieved[0];
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "the right-hand side allocated {} times",
        after - before
    );
}
