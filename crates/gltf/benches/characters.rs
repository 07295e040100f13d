//! Many characters, each at its own time: 10^4 (and 10^3) Foxes (24 joints; Survey, Walk and
//! Run in turn), advancing 1/60 s per frame. One frame: sampling, world matrices and
//! skinning matrices (local poses, world and skinning matrices stored, or the skinning
//! matrices alone). The plain reference does the same work per character with a binary
//! search per channel and `f64` slerp (`AnimationSet::sample_into`) and 4×4 matrices, in the
//! same run.
//!
//! `cargo bench -p kinema-gltf --features rayon --bench characters`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Mat4;
use kinema_gltf::{CharacterState, JointMatrix, Outputs, Rig, read_gltf};

fn rig() -> Rig {
    let path = kinema_testkit::khronos("Fox/glTF-Binary/Fox.glb");
    Rig::from_gltf(&read_gltf(&path).expect("the Fox test model")).unwrap()
}

fn characters(rig: &Rig, n: usize) -> Vec<CharacterState> {
    (0..n).map(|k| rig.character(k % rig.animations().clips.len(), k as f64 * 0.618_034 % 3.0)).collect()
}

fn bench(c: &mut Criterion) {
    let rig = rig();
    let mut g = c.benchmark_group("characters");
    for n in [1_000, 10_000] {
        // One frame: every character 1/60 s on, then evaluated by `evaluate`.
        let mut compiled = |name: &str, world: bool, evaluate: fn(&Rig, &mut [CharacterState])| {
            let mut chars = characters(&rig, n);
            if !world {
                for ch in &mut chars {
                    ch.set_outputs(&rig, Outputs::SKINNING);
                }
            }
            g.bench_function(format!("{n} foxes, cursors, {name}"), |b| {
                b.iter(|| {
                    for ch in chars.iter_mut() {
                        ch.time += 1.0 / 60.0;
                    }
                    evaluate(&rig, &mut chars);
                    black_box(chars[n / 2].skinning()[3]);
                })
            });
        };
        compiled("one core", true, Rig::evaluate_all);
        // What a renderer of skinned meshes reads: the skinning matrices (local poses and
        // world matrices made in the lanes, not stored).
        compiled("skinning only, one core", false, Rig::evaluate_all);
        compiled("rayon", true, Rig::evaluate_all_par);
        // A renderer's path: the skinning matrices of every character into one buffer (its
        // joint buffer), nothing stored per character.
        let mut chars = characters(&rig, n);
        for ch in &mut chars {
            ch.set_outputs(&rig, Outputs { local: false, world: false, skinning: false });
        }
        let mut flat = vec![JointMatrix::IDENTITY; n * rig.joint_count()];
        g.bench_function(format!("{n} foxes, cursors, skinning into one buffer, one core"), |b| {
            b.iter(|| {
                for ch in chars.iter_mut() {
                    ch.time += 1.0 / 60.0;
                }
                rig.evaluate_each_into(chars.iter_mut(), &mut flat);
                black_box(flat[n / 2]);
            })
        });
        // The plain reference: the same values with a binary search per channel.
        let mut chars = characters(&rig, n);
        let mut poses = rig.animations().rest.clone();
        let mut world = vec![Mat4::IDENTITY; poses.len()];
        let joints = rig.skeleton().skins[0].joints.len();
        let mut skin = vec![Mat4::IDENTITY; joints];
        g.bench_function(format!("{n} foxes, plain binary search, one core"), |b| {
            b.iter(|| {
                for ch in chars.iter_mut() {
                    ch.time += 1.0 / 60.0;
                    let clip = &rig.animations().clips[ch.clip];
                    let t = ch.playback.clip_time(ch.time, clip.start() as f64, clip.end() as f64);
                    rig.animations().sample_into(&[ch.clip], t, &mut poses);
                    // Plain 4×4 composition, parents first, then joint × inverse bind.
                    for &i in &rig.skeleton().order {
                        let (i, p) = (i as usize, &poses[i as usize]);
                        let m = Mat4::from_scale_rotation_translation(p.scale, p.rotation, p.translation);
                        world[i] = rig.skeleton().parents[i].map_or(m, |q| world[q as usize] * m);
                    }
                    let s = &rig.skeleton().skins[0];
                    for ((o, &j), b) in skin.iter_mut().zip(&s.joints).zip(&s.inverse_bind) {
                        *o = world[j as usize] * *b;
                    }
                    black_box(skin[3]);
                }
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
