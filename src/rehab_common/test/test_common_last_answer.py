"""LastAnswer and JointStateIntake: a re-sent state gets the same answer, older ones are dropped."""
from sensor_msgs.msg import JointState

from rehab_common.core.last_answer import NEW, REPEATED, RESEND, LastAnswer
from rehab_common.ros.intake import JointStateIntake

MS = 1_000_000


def test_resend_only_for_the_newest_stamp_once_it_is_answered():
    last = LastAnswer()
    assert last.classify(0) == NEW
    assert last.classify(0) == REPEATED          # accepted, answer still pending (tick waits)
    last.remember(0, ['cmd0'])
    assert last.classify(0) == RESEND and last.answer == ('cmd0',)
    assert last.classify(MS) == NEW
    assert last.classify(0) == REPEATED          # a newer state was accepted: 0 is just old
    last.remember(MS, ['terms1', 'cmd1'])
    assert last.classify(MS) == RESEND and last.answer == ('terms1', 'cmd1')
    assert last.classify(-5) == REPEATED


class FakeDiag:
    def __init__(self):
        self.counters, self.drops = {}, []

    def count(self, key, n=1):
        self.counters[key] = self.counters.get(key, 0) + n

    def drop(self, key, detail):
        self.drops.append((key, detail))


class FakePublisher:
    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def state(k, angle=0.1):
    msg = JointState(name=['knee'], position=[angle], velocity=[0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * MS, 1_000_000_000)
    return msg


def test_intake_republishes_the_same_objects_and_counts_it():
    diag, pub_a, pub_b = FakeDiag(), FakePublisher(), FakePublisher()
    intake = JointStateIntake(['knee'], diag)
    assert intake.accept(state(0)) == 0
    assert intake.accept(state(0)) is None and diag.counters == {'repeated_states': 1}  # not answered yet
    a, b = object(), object()
    intake.answer(0, (pub_a, a), (pub_b, b))
    assert intake.accept(state(0)) is None
    assert pub_a.sent == [a, a] and pub_b.sent == [b, b]
    assert diag.counters == {'repeated_states': 1, 'resent_answers': 1}
    assert intake.accept(state(1, angle=0.2)) == MS and intake.position[0] == 0.2 and intake.last_ns == MS
    assert intake.accept(state(0)) is None and diag.counters['repeated_states'] == 2
    assert pub_a.sent == [a, a]
    bad = state(2)
    bad.position = [float('nan')]
    assert intake.accept(bad) is None and diag.drops and diag.drops[0][0] == 'joint_state'
