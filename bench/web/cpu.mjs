// bench/web/cpu.mjs — CPU time of the headless chromium that a benchmark started, from /proc,
// shared by the drawing benchmarks (the host may be shared: rates alone mislead).
import fs from 'node:fs';

// CPU ms used so far by our chromium (the chromium processes descending from `root`, this
// script; other helpers' browsers are not counted): { main: the renderers' main threads, all:
// every thread of every chromium process }.
export function chromiumCpu(root) {
  const tick = 1000 / 100;   // USER_HZ
  const proc = {};
  for (const pid of fs.readdirSync('/proc').filter(x => /^\d+$/.test(x))) {
    try {
      const st = fs.readFileSync(`/proc/${pid}/stat`, 'utf8'), r = st.slice(st.lastIndexOf(')') + 2).split(' ');
      proc[pid] = { ppid: +r[1], cpu: (+r[11] + +r[12]) * tick };
    } catch (e) { /* exited */ }
  }
  let main = 0, all = 0;
  for (const pid in proc) {
    let a = +pid;
    while (a > 1 && a !== root) a = proc[a] ? proc[a].ppid : 0;
    if (a !== root || +pid === root) continue;
    try {
      const cmd = fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!/chromium/.test(cmd)) continue;
      all += proc[pid].cpu;
      if (!/--type=renderer/.test(cmd)) continue;
      const st = fs.readFileSync(`/proc/${pid}/task/${pid}/stat`, 'utf8'), r = st.slice(st.lastIndexOf(')') + 2).split(' ');
      main += (+r[11] + +r[12]) * tick;
    } catch (e) { /* exited */ }
  }
  return { main, all };
}
