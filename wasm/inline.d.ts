// Types of `rigstream/inline` (dist/inline.js): the same API as `rigstream`, module embedded.
export * from './index.js';
