import 'rigstream/worker';
