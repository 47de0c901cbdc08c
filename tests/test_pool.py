"""The task pool: results in order, and progress a log file can show."""

from executive.pool import map_tasks


def test_tasks_come_back_in_order_from_one_process_and_from_two():
    tasks = list(range(-5, 5))
    assert map_tasks(abs, tasks) == map_tasks(abs, tasks, workers=2) == [abs(t) for t in tasks]


def test_progress_to_a_log_file_is_a_line_per_task_done(capsys):
    map_tasks(abs, [-1, 2, -3], progress="trials")
    lines = capsys.readouterr().err.splitlines()
    assert [line.split(",")[0] for line in lines] == [
        "trials: 1 of 3 done", "trials: 2 of 3 done", "trials: 3 of 3 done"]


def test_no_progress_asked_for_writes_nothing(capsys):
    map_tasks(abs, [-1, 2])
    assert capsys.readouterr().err == ""
