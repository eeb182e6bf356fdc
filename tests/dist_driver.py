"""Run train.py's training under torchrun and dump this rank's final policy weights (for test_distributed.py)."""

import os

import torch

from legged_traverse.scripts.train import train
from legged_traverse.utils.cli import base_parser

p = base_parser("distributed test driver")
p.add_argument("--distributed", action="store_true")
p.add_argument("--dump_dir", required=True)
args = p.parse_args()
_, runner = train(args)
torch.save(runner.alg.get_policy().state_dict(), os.path.join(args.dump_dir, f"rank{os.environ.get('RANK', '0')}.pt"))
