//! An offline method handed to another worker: the analysis finished with
//! its answer is the analysis run in one place, bit for bit; a missing or
//! broken answer still gives that analysis; a broken job is an error that
//! says what is wrong.
#![cfg(not(target_arch = "wasm32"))]

use attitude_lab::estimators::handoff::{estimate_bytes, read_estimate, run_job, Job, Message};
use attitude_lab::presets::corrected::{analyze, start, CorrectedSettings, Method};
use attitude_lab::presets::shared::{estimates_length, read_estimates, read_readings, read_share, write_estimates};
use attitude_lab::simulate::{simulate_lab, SimulatorSettings};
use attitude_lab::workspace::Workspace;

/// The lab's simulated motion capture and its rest capture.
fn lab() -> Vec<attitude_lab::simulate::SimulatedCapture> {
    simulate_lab(5, &SimulatorSettings::default())
}

/// Starts the corrected analysis handing off, and answers it with the
/// handed-off method and its job.
fn started(settings: &CorrectedSettings) -> (attitude_lab::presets::corrected::Waiting, Vec<(Method, Vec<u8>)>) {
    let lab = lab();
    let mut jobs = Vec::new();
    let mut hand_off = |method: Method, job: Vec<u8>| {
        jobs.push((method, job));
        true
    };
    let waiting = start(&lab[3].capture, Some(&lab[0].capture), settings, Some(&mut hand_off), &mut |_, _| {}).unwrap();
    (waiting, jobs)
}

fn message(bytes: &[u8]) -> (usize, &[u8]) {
    (bytes.len(), bytes)
}

#[test]
fn the_smoother_run_elsewhere_gives_the_analysis_run_here() {
    let lab = lab();
    let mut settings = CorrectedSettings::default();
    // A changed setting of the method handed off travels with its job.
    settings.methods.set("smoother", &Method::best().settings(), "gyroscope_noise", 0.008).unwrap();
    let here = analyze(&lab[3].capture, Some(&lab[0].capture), &settings).unwrap();

    let (waiting, jobs) = started(&settings);
    assert_eq!(jobs.len(), 1);
    assert_eq!(jobs[0].0.key(), "smoother");
    assert_eq!(waiting.handed_off(), Some(jobs[0].0));
    let answer = run_job(&jobs[0].1).unwrap();
    let (length, mut source) = message(&answer);
    let elsewhere = waiting.finish(&lab[3].capture, Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap();
    assert_eq!(elsewhere, here);

    // And the setting mattered: at its default the smoother's attitudes differ.
    let default = analyze(&lab[3].capture, Some(&lab[0].capture), &CorrectedSettings::default()).unwrap();
    assert_ne!(default.method(Method::best()).attitudes, here.method(Method::best()).attitudes);

    // Captures of integer counts, as a file gives them, go as 16-bit
    // counts: the same analysis again.
    let read = |simulated: &attitude_lab::simulate::SimulatedCapture| {
        attitude_lab::capture::parse(&simulated.capture.name, simulated.lab_format().as_bytes(), Default::default()).unwrap()
    };
    let (motion, rest) = (read(&lab[3]), read(&lab[0]));
    assert!(motion.samples.is_compact());
    let here = analyze(&motion, Some(&rest), &settings).unwrap();
    let mut jobs = Vec::new();
    let mut hand_off = |_: Method, job: Vec<u8>| {
        jobs.push(job);
        true
    };
    let waiting = start(&motion, Some(&rest), &settings, Some(&mut hand_off), &mut |_, _| {}).unwrap();
    assert!(jobs[0].len() < 27 * motion.len() + 2048, "{} bytes for {} samples", jobs[0].len(), motion.len());
    let answer = run_job(&jobs[0]).unwrap();
    let (length, mut source) = message(&answer);
    assert_eq!(waiting.finish(&motion, Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap(), here);
}

#[test]
fn the_share_of_the_angles_read_elsewhere_gives_the_analysis_read_here() {
    let lab = lab();
    let settings = CorrectedSettings::default();
    let here = analyze(&lab[3].capture, Some(&lab[0].capture), &settings).unwrap();
    let finish = |cut: usize| {
        let (waiting, jobs) = started(&settings);
        let job = Job::read(&jobs[0].1).unwrap();
        let share = job.share.as_ref().expect("the job names a share");
        let keys: Vec<&str> = share.methods.iter().map(|m| m.key()).collect();
        // The online methods but the first third (the quaternion view shares TRIAD's).
        assert_eq!(keys, ["complementary", "strapdown", "triad", "trapz"]);
        let estimate = job.run();
        let answer = estimate_bytes(&estimate);
        let (length, mut source) = message(&answer);
        let finishing = waiting.finish_here(&lab[3].capture, Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap();
        assert!(finishing.awaits_readings());
        let readings = read_share(&job, &estimate, None);
        let sent = &readings[..readings.len() - cut];
        let (length, mut source) = message(sent);
        finishing.complete(Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap()
    };
    // Read there: the same analysis, to the bit.
    assert_eq!(finish(0), here);
    // Readings cut short: read here instead, with a note, the same numbers.
    let mended = finish(9);
    assert_eq!((&mended.methods, &mended.comparisons), (&here.methods, &here.comparisons));
    let note = mended.notes.iter().find(|n| n.contains("readings")).expect("a note on the broken readings");
    assert!(note.contains("its methods' angles were read in this one instead"), "{note}");

    // Readings for other methods or samples are refused, saying so.
    let (_, jobs) = started(&settings);
    let job = Job::read(&jobs[0].1).unwrap();
    let readings = read_share(&job, &job.run(), None);
    let methods = job.share.as_ref().unwrap().methods.clone();
    let refused = |methods: &[Method], samples: usize| {
        let (length, mut source) = message(&readings);
        read_readings(Message { source: &mut source, length }, methods, samples).unwrap_err().to_string()
    };
    let n = job.len();
    assert!(refused(&methods, n + 1).contains(&format!("4 methods over {n} samples for 4 over {}", n + 1)));
    assert!(refused(&[methods[0], methods[2], methods[1], methods[3]], n).contains("`strapdown` where `triad` was asked for"));
    assert!(refused(&methods[..3], n).contains("4 methods over"));
}

#[test]
fn the_share_read_from_the_estimates_sent_is_the_share_run_there() {
    let settings = CorrectedSettings::default();
    let (waiting, jobs) = started(&settings);
    let job = Job::read(&jobs[0].1).unwrap();
    let estimate = job.run();
    let shared = waiting.shared_estimates();
    let keys: Vec<&str> = shared.iter().map(|(m, _)| m.key()).collect();
    assert_eq!(keys, ["complementary", "strapdown", "triad", "trapz"]);
    let mut sent = Vec::new();
    write_estimates(&shared, &mut |block| {
        assert!(block.len() <= 1 << 16, "a block of {} bytes", block.len());
        sent.extend_from_slice(block);
    });
    assert_eq!(sent.len(), estimates_length(&shared));
    let read_with = |bytes: &[u8]| {
        let (length, mut source) = message(bytes);
        read_share(&job, &estimate, Some(Message { source: &mut source, length }))
    };
    let run_there = read_share(&job, &estimate, None);
    assert_eq!(read_with(&sent), run_there);

    // They are what is read: another capture's estimates (as many samples) give other readings.
    let other = simulate_lab(6, &SimulatorSettings::default());
    let mut ignored = |_: Method, _: Vec<u8>| true;
    let elsewhere = start(&other[3].capture, Some(&other[0].capture), &settings, Some(&mut ignored), &mut |_, _| {}).unwrap();
    let mut theirs = Vec::new();
    write_estimates(&elsewhere.shared_estimates(), &mut |block| theirs.extend_from_slice(block));
    // As many samples of the same methods (their flags, and so their
    // bytes, differ): read, not refused and run there.
    let (length, mut source) = message(&theirs);
    let methods: Vec<Method> = shared.iter().map(|(m, _)| *m).collect();
    assert_eq!(read_estimates(Message { source: &mut source, length }, &methods, job.len()).unwrap().len(), 4);
    assert_ne!(read_with(&theirs), run_there);

    // Estimates that cannot be read are run there instead: the same readings.
    assert_eq!(read_with(&sent[..sent.len() - 5]), run_there);
    let refused = |bytes: &[u8], methods: &[Method]| {
        let (length, mut source) = message(bytes);
        read_estimates(Message { source: &mut source, length }, methods, job.len()).unwrap_err().to_string()
    };
    let cut = refused(&sent[..sent.len() - 5], &methods);
    assert!(cut.ends_with("it ends before the angles"), "{cut}");
    assert!(refused(&sent, &[methods[0], methods[2], methods[1], methods[3]]).contains("`strapdown` where `triad` was asked for"));
    assert!(refused(&sent, &methods[..2]).contains("they hold 4 methods for 2"));
}

#[test]
fn the_shares_methods_run_first_and_their_estimates_go_before_the_others_run() {
    // So that the other worker, once it has answered, reads them while
    // this one runs the rest, rather than waiting for all of it.
    let lab = lab();
    let events = std::cell::RefCell::new(Vec::<String>::new());
    let mut sent = Vec::new();
    let mut hand_off = |_: Method, _: Vec<u8>| true;
    let mut share = |estimates: &[(Method, &attitude_lab::estimators::Estimate)]| {
        events.borrow_mut().push("shared".to_string());
        write_estimates(estimates, &mut |block| sent.extend_from_slice(block));
    };
    let mut progress = |stage: &str, _: f64| events.borrow_mut().push(stage.to_string());
    let settings = attitude_lab::analysis::Settings::default();
    attitude_lab::analysis::start(&lab[3].capture, Some(&lab[0].capture), &settings, &mut hand_off, &mut share, &mut progress).unwrap();
    let events = events.into_inner();
    let at = |stage: &str| events.iter().position(|e| e == stage).unwrap_or_else(|| panic!("`{stage}` in {events:?}"));
    let label = |key: &str| Method::all().iter().find(|m| m.key() == key).unwrap().label();
    assert_eq!(events.iter().filter(|e| *e == "shared").count(), 1, "{events:?}");
    // Natively each run of methods tells its first one.
    assert!(at(label("complementary")) < at("shared"), "{events:?}");
    for later in [label("vqf"), "alignment check", "report preset"] {
        assert!(at("shared") < at(later), "`{later}` in {events:?}");
    }
    // The estimates the analysis has once every method has run.
    let (waiting, _) = started(&CorrectedSettings::default());
    let mut expected = Vec::new();
    write_estimates(&waiting.shared_estimates(), &mut |block| expected.extend_from_slice(block));
    assert!(!expected.is_empty());
    assert_eq!(sent, expected);
}

#[test]
fn without_an_answer_or_with_a_broken_one_the_method_runs_here() {
    let lab = lab();
    let settings = CorrectedSettings::default();
    let here = analyze(&lab[3].capture, Some(&lab[0].capture), &settings).unwrap();

    let (waiting, _) = started(&settings);
    assert_eq!(waiting.finish(&lab[3].capture, None, &mut |_, _| {}).unwrap(), here);

    let (waiting, jobs) = started(&settings);
    let answer = run_job(&jobs[0].1).unwrap();
    let cut = &answer[..answer.len() - 5];
    let (length, mut source) = message(cut);
    let mended = waiting.finish(&lab[3].capture, Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap();
    assert_eq!(mended.methods, here.methods);
    assert_eq!(mended.comparisons, here.comparisons);
    let note = mended.notes.iter().find(|n| n.contains("unreadable")).expect("a note on the broken answer");
    assert!(note.contains("ends before the flags") && note.contains("Smoother (offline) ran in this one instead"), "{note}");
}

#[test]
fn an_estimate_for_another_capture_is_refused() {
    let lab = lab();
    let (waiting, jobs) = started(&CorrectedSettings::default());
    let samples = waiting.finish(&lab[3].capture, None, &mut |_, _| {}).unwrap().time_s.len();
    let answer = run_job(&jobs[0].1).unwrap();
    let (length, mut source) = message(&answer);
    let error = read_estimate(Message { source: &mut source, length }, samples + 1).unwrap_err().to_string();
    assert!(error.contains(&format!("attitudes, {samples} flags")) && error.contains(&format!("for {} samples", samples + 1)), "{error}");
}

#[test]
fn a_broken_job_is_an_error_naming_what_is_wrong() {
    let (_, jobs) = started(&CorrectedSettings::default());
    let job = &jobs[0].1;
    let error = |bytes: &[u8]| run_job(bytes).unwrap_err().to_string();

    assert!(error(b"hello").contains("does not start with \"attitude-lab method job 3\""), "{}", error(b"hello"));
    // Every count is checked against what follows it before anything is read.
    let samples = lab()[3].capture.len();
    let cut = error(&job[..job.len() - 1]);
    assert!(
        cut.contains("method job is unreadable") && cut.contains(&format!("the sample count ({samples}) is more than it holds")),
        "{cut}"
    );
    let mut longer = job.clone();
    longer.push(0);
    assert!(error(&longer).contains("1 bytes follow its end"), "{}", error(&longer));

    // The method's key follows the first line (a u32 length, then the key).
    let at = b"attitude-lab method job 3\n".len() + 4;
    assert_eq!(&job[at..at + 8], b"smoother");
    let mut unknown = job.clone();
    unknown[at..at + 8].copy_from_slice(b"smoothex");
    assert!(error(&unknown).contains("no method `smoothex`"), "{}", error(&unknown));

    // A huge sample count is refused before anything is allocated for it.
    // The count comes just before the samples: each its time and nine
    // counts (as read: the simulator's counts include −0).
    let mut huge = job.clone();
    assert!(!lab()[3].capture.samples.is_compact());
    let count_at = huge.len() - 80 * samples - 8;
    assert_eq!(huge[count_at..count_at + 8], (samples as u64).to_le_bytes());
    huge[count_at..count_at + 8].copy_from_slice(&(u64::MAX / 2).to_le_bytes());
    assert!(error(&huge).contains(&format!("the sample count ({}) is more than it holds", u64::MAX / 2)), "{}", error(&huge));
    // A setting out of its range is refused by the setting's own check.
    let mut settings = CorrectedSettings::default();
    settings.methods.set("smoother", &Method::best().settings(), "gyroscope_noise", 0.5).unwrap();
    let (_, jobs) = started(&settings);
    let mut wrong = jobs[0].1.clone();
    let value_at = at + 8 + 4 + 4 + "gyroscope_noise".len();
    assert_eq!(wrong[value_at..value_at + 8], 0.5f64.to_le_bytes());
    wrong[value_at..value_at + 8].copy_from_slice(&7.0f64.to_le_bytes());
    assert!(error(&wrong).contains("setting `smoother.gyroscope_noise`: expected a number from"), "{}", error(&wrong));
}

#[test]
fn a_change_while_waiting_forgets_the_started_analysis() {
    let lab = lab();
    let samples = lab[3].capture.len();
    let mut workspace = Workspace::new();
    for simulated in lab {
        workspace.add(simulated.capture);
    }
    let here = workspace.analysis().unwrap().clone();
    assert_eq!(here.corrected.time_s.len(), samples, "the motion capture is analysed");
    workspace.set_setting("smoother.gyroscope_noise", "0.008").unwrap();

    let mut jobs = Vec::new();
    let mut hand_off = |_: Method, job: Vec<u8>| {
        jobs.push(job);
        true
    };
    // The share's estimates go out once, those of the methods its job names.
    let mut shares = Vec::new();
    let mut share = |estimates: &[(Method, &attitude_lab::estimators::Estimate)]| {
        shares.push(estimates.iter().map(|(m, e)| (m.key(), e.attitudes.len())).collect::<Vec<_>>())
    };
    assert!(workspace.start_analysis(&mut hand_off, &mut share, &mut |_, _| {}).unwrap());
    assert_eq!(shares, [[("complementary", samples), ("strapdown", samples), ("triad", samples), ("trapz", samples)]]);
    // Back to the default before the answer comes: that answer is for
    // nothing any more, and is not used.
    workspace.set_setting("smoother.gyroscope_noise", "0.005").unwrap();
    let answer = run_job(&jobs[0]).unwrap();
    let (length, mut source) = message(&answer);
    workspace.finish_analysis(Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap();
    assert_eq!(workspace.analysis().unwrap().corrected, here.corrected);

    // Asked for while it waits, the analysis is finished here.
    let mut hand_off = |_: Method, _: Vec<u8>| true;
    workspace.set_setting("smoother.gyroscope_noise", "0.008").unwrap();
    assert!(workspace.start_analysis(&mut hand_off, &mut |_| {}, &mut |_, _| {}).unwrap());
    let waited = workspace.analysis().unwrap().corrected.clone();
    assert_ne!(waited, here.corrected);
    workspace.set_setting("smoother.gyroscope_noise", "0.005").unwrap();
    // A hand-off refused runs every method here, and nothing waits.
    let mut refuse = |_: Method, _: Vec<u8>| false;
    assert!(!workspace.start_analysis(&mut refuse, &mut |_| {}, &mut |_, _| {}).unwrap());
    assert_eq!(workspace.analysis().unwrap().corrected, here.corrected);
}

#[test]
fn an_analysis_begun_with_triad_alone_draws_its_charts_first_and_ends_as_one_run_at_once() {
    use attitude_lab::plot::ChartStyle;
    use attitude_lab::workspace::Chart;
    use plotters::prelude::*;
    let svg = |workspace: &mut Workspace, chart: Chart| {
        let mut text = String::new();
        {
            let area = SVGBackend::with_string(&mut text, (640, 300)).into_drawing_area();
            workspace.draw(chart, &area, &ChartStyle::default()).unwrap();
        }
        text
    };
    let fresh = || {
        let mut workspace = Workspace::new();
        for simulated in lab() {
            workspace.add(simulated.capture);
        }
        workspace
    };
    let mut whole = fresh();
    let here = whole.analysis().unwrap().clone();
    let triad = Chart::Method(Method::triad());
    let quat = Chart::Method("quat".parse().unwrap());
    let (triad_chart, quat_chart) = (svg(&mut whole, triad), svg(&mut whole, quat));

    // Begun: the smoother handed off, TRIAD run, and its charts (its own and
    // its twin's) drawn as the whole analysis draws them.
    let mut workspace = fresh();
    let mut jobs = Vec::new();
    let mut hand_off = |method: Method, job: Vec<u8>| {
        jobs.push((method, job));
        true
    };
    let mut stages = Vec::new();
    let early = workspace.begin_analysis(&mut hand_off, &mut |stage, _| stages.push(stage.to_string())).unwrap();
    assert_eq!(early, [triad, quat]);
    assert_eq!(stages, ["calibration", Method::triad().label()]);
    assert_eq!(jobs.len(), 1);
    assert_eq!(jobs[0].0, Method::best());
    assert_eq!(svg(&mut workspace, triad), triad_chart);
    assert_eq!(svg(&mut workspace, quat), quat_chart);
    // Asked again, nothing more is run or handed off.
    assert_eq!(workspace.begin_analysis(&mut |_, _| panic!("handed off twice"), &mut |_, _| {}).unwrap(), [triad, quat]);
    // Going on: the other methods here, the smoother's answer from its job.
    assert!(workspace.start_analysis(&mut |_, _| panic!("handed off twice"), &mut |_| {}, &mut |_, _| {}).unwrap());
    let answer = run_job(&jobs[0].1).unwrap();
    let (length, mut source) = message(&answer);
    workspace.finish_analysis(Some(Message { source: &mut source, length }), &mut |_, _| {}).unwrap();
    assert_eq!(*workspace.analysis().unwrap(), here);
    // Nothing more to begin with an analysis at hand.
    assert!(workspace.begin_analysis(&mut |_, _| true, &mut |_, _| {}).unwrap().is_empty());

    // Begun, then asked for whole: it goes on here, the smoother too.
    let mut workspace = fresh();
    workspace.begin_analysis(&mut |_, _| true, &mut |_, _| {}).unwrap();
    assert_eq!(*workspace.analysis().unwrap(), here);

    // A change after it began forgets it: the charts are the new settings'.
    let mut workspace = fresh();
    workspace.begin_analysis(&mut |_, _| true, &mut |_, _| {}).unwrap();
    workspace.set_setting("accelerometer-map", "x,y,z").unwrap();
    let changed = svg(&mut workspace, triad);
    let mut other = fresh();
    other.set_setting("accelerometer-map", "x,y,z").unwrap();
    assert_eq!(changed, svg(&mut other, triad));
    assert_ne!(changed, triad_chart);

    // The report preset charts no corrected method: nothing to draw first,
    // and the analysis goes on as it began.
    let mut workspace = fresh();
    workspace.set_setting("preset", "report").unwrap();
    let report = workspace.analysis().unwrap().clone();
    let mut workspace = fresh();
    workspace.set_setting("preset", "report").unwrap();
    assert!(workspace.begin_analysis(&mut |_, _| false, &mut |_, _| {}).unwrap().is_empty());
    assert!(!workspace.start_analysis(&mut |_, _| false, &mut |_| {}, &mut |_, _| {}).unwrap());
    assert_eq!(*workspace.analysis().unwrap(), report);
}
