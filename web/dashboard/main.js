// The /dashboard page: a RigDashboard filling the window, its source from ?src= (default: the
// recorded example), and window.rigstreamDashboard for tests and the console. ?paused starts
// paused, ?latency=S sets the live target latency, ?stalled=S when a live source counts as stalled.
import { RigDashboard } from './dashboard.js';

const params = new URLSearchParams(location.search);
const src = params.get('src') || '/examples/data/recorded/manifest.json';
const seconds = (name) => (Number(params.get(name)) > 0 ? Number(params.get(name)) : undefined);
const dashboard = new RigDashboard(document.getElementById('dashboard'), {
  autoplay: !params.has('paused'), targetLatency: seconds('latency'), stalledSeconds: seconds('stalled'),
});
window.rigstreamDashboard = {
  dashboard,
  state: () => dashboard.state(),
  ready: dashboard.load(src).then(() => true, () => false),  // a failure is shown in the page
};
