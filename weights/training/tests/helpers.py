import os
import sys

TRAINING_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if TRAINING_DIR not in sys.path:
    sys.path.insert(0, TRAINING_DIR)
REPO = os.path.normpath(os.path.join(TRAINING_DIR, '..', '..'))
SHARED = os.environ.get('DEIXIS_SHARED_DIR', os.path.join(REPO, '..', 'shared'))
OFFICIAL = os.path.join(SHARED, 'official')
