// The C# binding (capi/unity/Runtime/Deixis.cs) under Mono against
// libdeixis.so:
//   1. every struct's size and every field's offset and size equal the C
//      compiler's (LAYOUT.txt, written by tests/capi/c_layout.c);
//   2. the demo session driven through Avatar.StepFrame / PoseAt /
//      LatestOutput equals `deixis retarget`'s output (CLI.csv), every value
//      within 1e-6 plus one unit in the 7th significant digit of the CLI's
//      value (it prints %.7g: rounding is half a unit), and the joints'
//      world positions of fingertip and head equal its IK columns;
//   3. errors become DeixisException with the library's message; refused
//      samples come back as codes; a disposed avatar is refused;
//   4. the per-frame calls allocate no managed memory.
//
//   mono DeixisTest.exe SESSION.csv CLI.csv LAYOUT.txt
using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Runtime.InteropServices;
using Deixis;

static class DeixisTest
{
    static int failures = 0, checks = 0;

    static void Expect(bool ok, string what)
    {
        ++checks;
        if (!ok)
        {
            ++failures;
            if (failures <= 20) Console.Error.WriteLine("DeixisTest: " + what);
        }
    }

    // A CSV of numbers with a header row: column name -> index, rows.
    sealed class Table
    {
        public readonly Dictionary<string, int> Columns = new Dictionary<string, int>();
        public readonly List<double[]> Rows = new List<double[]>();

        public Table(string path)
        {
            string[] lines = File.ReadAllLines(path);
            string[] names = lines[0].Split(',');
            for (int c = 0; c < names.Length; ++c) Columns[names[c]] = c;
            for (int i = 1; i < lines.Length; ++i)
            {
                if (lines[i].Length == 0) continue;
                string[] fields = lines[i].Split(',');
                if (fields.Length != names.Length) throw new InvalidDataException(path + ":" + (i + 1) + ": " + fields.Length + " fields");
                double[] row = new double[fields.Length];
                for (int c = 0; c < fields.Length; ++c) row[c] = double.Parse(fields[c], NumberStyles.Float, CultureInfo.InvariantCulture);
                Rows.Add(row);
            }
        }

        public double At(int row, string column)
        {
            int c;
            if (!Columns.TryGetValue(column, out c)) throw new InvalidDataException("no column " + column);
            return Rows[row][c];
        }
    }

    // head_time_s -> headTimeS: the binding's field names are the header's in camel case.
    static string Camel(string snake)
    {
        string[] parts = snake.Split('_');
        string s = parts[0];
        for (int i = 1; i < parts.Length; ++i) s += char.ToUpperInvariant(parts[i][0]) + parts[i].Substring(1);
        return s;
    }

    static void CheckLayout(string layoutPath)
    {
        var types = new Dictionary<string, Type> {
            { "deixis_avatar_settings", typeof(AvatarSettings) },
            { "deixis_tracking", typeof(Tracking) },
            { "deixis_effectors", typeof(Effectors) } };
        var fieldsSeen = new Dictionary<string, int>();
        int lines = 0;
        foreach (string line in File.ReadAllLines(layoutPath))
        {
            string[] p = line.Split(' ');
            if (p.Length < 3) continue;
            ++lines;
            Type t = types[p[0]];
            if (p[1] == "sizeof")
            {
                int cs = int.Parse(p[2], CultureInfo.InvariantCulture);
                Expect(Marshal.SizeOf(t) == cs, p[0] + ": C sizeof " + cs + ", C# Marshal.SizeOf " + Marshal.SizeOf(t));
                continue;
            }
            string name = Camel(p[1]);
            var field = t.GetField(name);
            if (field == null)
            {
                Expect(false, p[0] + "." + p[1] + ": no field " + name + " in " + t.Name);
                continue;
            }
            int offset = int.Parse(p[2], CultureInfo.InvariantCulture), size = int.Parse(p[3], CultureInfo.InvariantCulture);
            int csOffset = (int)Marshal.OffsetOf(t, name);
            Type ft = field.FieldType.IsEnum ? Enum.GetUnderlyingType(field.FieldType) : field.FieldType;
            int csSize = Marshal.SizeOf(ft);
            Expect(csOffset == offset, p[0] + "." + p[1] + ": C offset " + offset + ", C# " + csOffset);
            Expect(csSize == size, p[0] + "." + p[1] + ": C size " + size + ", C# " + csSize);
            int n;
            fieldsSeen.TryGetValue(p[0], out n);
            fieldsSeen[p[0]] = n + 1;
        }
        Expect(lines > 30, "the layout file has " + lines + " lines");
        foreach (var kv in types)
        {
            int n;
            fieldsSeen.TryGetValue(kv.Key, out n);
            int csFields = kv.Value.GetFields(System.Reflection.BindingFlags.Public | System.Reflection.BindingFlags.Instance).Length;
            Expect(n == csFields, kv.Key + ": " + n + " C fields, " + csFields + " in " + kv.Value.Name);
        }
    }

    // The CLI prints %.7g: one unit in its 7th significant digit.
    static double SeventhDigit(double v)
    {
        if (v == 0.0) return 0.0;
        return Math.Pow(10.0, Math.Floor(Math.Log10(Math.Abs(v))) - 6.0);
    }

    static int Joint(Avatar a, string name)
    {
        for (int j = 0; j < a.JointCount; ++j)
            if (a.JointName(j) == name) return j;
        return -1;
    }

    static void CheckSession(string sessionPath, string cliPath)
    {
        var session = new Table(sessionPath);
        var cli = new Table(cliPath);
        Expect(session.Rows.Count == cli.Rows.Count && session.Rows.Count > 100,
               "session rows " + session.Rows.Count + ", CLI rows " + cli.Rows.Count);
        if (session.Rows.Count != cli.Rows.Count) return;

        Avatar avatar;
        using (Model model = Model.LoadDefault())
            avatar = new Avatar(model, AvatarSettings.Default());  // the CLI's defaults; the avatar keeps the model
        int tip = Joint(avatar, "RightHandIndex4"), head = Joint(avatar, "Head");
        Expect(avatar.JointCount > 0 && avatar.JointName(0) == "Hips" && tip > 0 && head > 0,
               "joints: " + avatar.JointCount + ", tip " + tip + ", head " + head);
        if (tip < 0 || head < 0) return;

        var effectors = new Effectors();
        var local = new float[4 * avatar.JointCount];
        var worldRotation = new float[4 * avatar.JointCount];
        var worldPosition = new float[3 * avatar.JointCount];
        var y = new float[Avatar.NetworkOutputs];
        var got = new Dictionary<string, double>();
        int compared = 0, outside = 0;
        double worst = 0.0;
        for (int r = 0; r < session.Rows.Count; ++r)
        {
            Func<string, float> f = c => (float)session.At(r, c);
            Func<string, Vec3> v3 = p => new Vec3(f(p + "x"), f(p + "y"), f(p + "z"));
            // As the CLI reads a session: quaternions normalised in double, then rounded to float.
            Func<string, Quat> q = p =>
            {
                double x = session.At(r, p + "qx"), y_ = session.At(r, p + "qy"), z = session.At(r, p + "qz"), w = session.At(r, p + "qw");
                double n = Math.Sqrt(x * x + y_ * y_ + z * z + w * w);
                return new Quat((float)(x / n), (float)(y_ / n), (float)(z / n), (float)(w / n));
            };
            double time = session.At(r, "time");
            Status s = avatar.StepFrame(time, new PoseData(v3("head_p"), q("head_")), new PoseData(v3("hand_p"), q("hand_")),
                                        v3("tip_p"), v3("user_target_"), v3("avatar_target_"));
            Expect(s == Status.Ok, "row " + r + ": StepFrame " + s);
            Expect(avatar.PoseAt(time, ref effectors, local, worldRotation, worldPosition), "row " + r + ": no pose");
            Vec3 ikTip, ikHead;
            Expect(avatar.LatestOutput(y, out ikTip, out ikHead), "row " + r + ": no output");
            Expect(effectors.networkFrame == (ulong)r, "row " + r + ": network frame " + effectors.networkFrame);

            got["time"] = time;
            got["head_px"] = effectors.headPosition.x; got["head_py"] = effectors.headPosition.y; got["head_pz"] = effectors.headPosition.z;
            got["head_qx"] = effectors.headRotation.x; got["head_qy"] = effectors.headRotation.y;
            got["head_qz"] = effectors.headRotation.z; got["head_qw"] = effectors.headRotation.w;
            got["hand_px"] = effectors.wristPosition.x; got["hand_py"] = effectors.wristPosition.y; got["hand_pz"] = effectors.wristPosition.z;
            got["hand_qx"] = effectors.wristRotation.x; got["hand_qy"] = effectors.wristRotation.y;
            got["hand_qz"] = effectors.wristRotation.z; got["hand_qw"] = effectors.wristRotation.w;
            got["tip_px"] = effectors.fingertipPosition.x; got["tip_py"] = effectors.fingertipPosition.y; got["tip_pz"] = effectors.fingertipPosition.z;
            for (int k = 0; k < Avatar.NetworkOutputs; ++k) got["y" + k] = y[k];
            got["ik_tip_px"] = ikTip.x; got["ik_tip_py"] = ikTip.y; got["ik_tip_pz"] = ikTip.z;
            got["ik_head_px"] = ikHead.x; got["ik_head_py"] = ikHead.y; got["ik_head_pz"] = ikHead.z;
            string[] axes = { "x", "y", "z" };
            for (int k = 0; k < 3; ++k)
            {
                got["joint:ik_tip_p" + axes[k]] = worldPosition[3 * tip + k];
                got["joint:ik_head_p" + axes[k]] = worldPosition[3 * head + k];
            }
            foreach (var kv in got)
            {
                string column = kv.Key.StartsWith("joint:") ? kv.Key.Substring(6) : kv.Key;
                double want = cli.At(r, column);
                double allowed = 1e-6 + SeventhDigit(want);
                double err = Math.Abs(kv.Value - want);
                ++compared;
                worst = Math.Max(worst, err / allowed);
                if (!(err <= allowed))
                {
                    ++outside;
                    Expect(false, "row " + r + ", " + kv.Key + ": C# " + kv.Value.ToString("R") + ", CLI " + want.ToString("R"));
                }
            }
        }
        Expect(compared == session.Rows.Count * 51, compared + " values compared");
        Console.WriteLine("DeixisTest: " + session.Rows.Count + " rows, " + compared + " values, " + outside +
                          " outside 1e-6 + one unit in the 7th digit (worst " + worst.ToString("F2") + " of it)");

        // Refused samples come back as codes and leave the avatar running.
        double t = session.At(session.Rows.Count - 1, "time");
        var good = new PoseData(new Vec3(0f, 1.6f, 0f), Quat.Identity);
        var target = new Vec3(0f, 1f, 2f);
        Expect(avatar.StepFrame(t, good, good, new Vec3(0.2f, 1.3f, 0.5f), target, target) == Status.ErrorTime, "same time: ErrorTime");
        var nan = new PoseData(new Vec3(float.NaN, 1.6f, 0f), Quat.Identity);
        Expect(avatar.StepFrame(t + 0.1, nan, nan, new Vec3(0.2f, 1.3f, 0.5f), target, target) == Status.ErrorNonFinite, "NaN: ErrorNonFinite");
        var tracking = new Tracking();
        tracking.SetHead(t + 0.2, new Vec3(0f, 1.6f, 0f), new Quat(0f, 0f, 0f, 2f));
        Expect(avatar.Step(ref tracking, target, target) == Status.ErrorBadRotation, "|q| = 2: ErrorBadRotation");
        // Misuse throws with the library's message.
        try
        {
            avatar.PoseAt(double.NaN, ref effectors);
            Expect(false, "PoseAt(NaN) did not throw");
        }
        catch (DeixisException e)
        {
            Expect(e.Status == Status.ErrorNonFinite && e.Message.Contains("deixis_avatar_pose_at") && e.NativeMessage.Length > 0,
                   "PoseAt(NaN): " + e.Status + " " + e.Message);
        }
        try
        {
            avatar.PoseAt(t, ref effectors, new float[4]);
            Expect(false, "PoseAt with a short joint array did not throw");
        }
        catch (DeixisException e)
        {
            Expect(e.Status == Status.ErrorOutOfRange && e.NativeMessage.Contains("joint_capacity"), "short array: " + e.Message);
        }
        avatar.Reset();
        Expect(!avatar.PoseAt(t, ref effectors), "after Reset: no pose");
        avatar.Dispose();
        avatar.Dispose();  // twice is harmless
        try
        {
            avatar.Reset();
            Expect(false, "a disposed avatar was used");
        }
        catch (ObjectDisposedException)
        {
            Expect(true, "");
        }
    }

    static void CheckErrors(string notWeightsPath)
    {
        try
        {
            Model.LoadFile("/nonexistent-deixis-dir/model.bin");
            Expect(false, "LoadFile of a missing file did not throw");
        }
        catch (DeixisException e)
        {
            Expect(e.Status == Status.ErrorLoad && e.Message.Contains("/nonexistent-deixis-dir/model.bin") && e.NativeMessage.Length > 0,
                   "missing file: " + e.Message);
        }
        try
        {
            Model.LoadFile(notWeightsPath);
            Expect(false, "LoadFile of a CSV did not throw");
        }
        catch (DeixisException e)
        {
            Expect(e.Status == Status.ErrorLoad && e.NativeMessage.Length > 0, "CSV as weights: " + e.Message);
        }
        try
        {
            Model.LoadMemory(new byte[] { 1, 2, 3, 4, 5, 6, 7, 8 });
            Expect(false, "LoadMemory of 8 bytes did not throw");
        }
        catch (DeixisException e)
        {
            Expect(e.Status == Status.ErrorLoad && e.NativeMessage.Length > 0, "8 bytes as weights: " + e.Message);
        }
        using (Model model = Model.LoadDefault())
        {
            AvatarSettings s = AvatarSettings.Default();
            Expect(s.structSize == (uint)Marshal.SizeOf(typeof(AvatarSettings)) && Math.Abs(s.userHeightM - 1.70f) < 1e-6f &&
                   s.calibrateUserRoot == 1 && s.transitionFrames == 15, "AvatarSettings.Default()");
            s.userHeightM = 3.0f;
            try
            {
                new Avatar(model, s).Dispose();
                Expect(false, "a 3 m user was accepted");
            }
            catch (DeixisException e)
            {
                Expect(e.Status == Status.ErrorOutOfRange && e.NativeMessage.Contains("user_height_m"), "3 m user: " + e.Message);
            }
            s = AvatarSettings.Default();
            s.structSize = 4;
            try
            {
                new Avatar(model, s).Dispose();
                Expect(false, "a wrong struct size was accepted");
            }
            catch (DeixisException e)
            {
                Expect(e.Status == Status.ErrorStructSize, "struct size: " + e.Message);
            }
        }
    }

    // The per-frame calls allocate no managed memory (structs by reference,
    // caller-owned arrays pinned, SafeHandles not boxed): GC's own count.
    static void CheckNoAllocation()
    {
        Avatar avatar;
        using (Model model = Model.LoadDefault())
            avatar = new Avatar(model, AvatarSettings.Default());
        var head = new PoseData(new Vec3(0f, 1.6f, 0f), Quat.Identity);
        var wrist = new PoseData(new Vec3(0.22f, 1.3f, 0.35f), Quat.Identity);
        var fingertip = new Vec3(0.22f, 1.3f, 0.5f);
        var userTarget = new Vec3(0.5f, 1.2f, 3f);
        var avatarTarget = new Vec3(-1f, 1f, 2.5f);
        var effectors = new Effectors();
        var rotations = new float[4 * avatar.JointCount];
        var positions = new float[3 * avatar.JointCount];
        var y = new float[Avatar.NetworkOutputs];
        var tracking = new Tracking();
        Vec3 ikTip, ikHead;
        long before = 0;
        int ok = 0;
        for (int frame = 0; frame < 200; ++frame)
        {
            if (frame == 20) before = GC.GetAllocatedBytesForCurrentThread();  // after the JIT's first calls
            double t = frame / 90.0;
            if (frame % 2 == 0)
            {
                if (avatar.StepFrame(t, head, wrist, fingertip, userTarget, avatarTarget) == Status.Ok) ++ok;
            }
            else
            {
                tracking.SetHead(t, head.position, head.rotation);
                tracking.SetWrist(t, wrist.position, wrist.rotation);
                tracking.SetFingertip(t, fingertip);
                if (avatar.Step(ref tracking, userTarget, avatarTarget) == Status.Ok) ++ok;
            }
            if (avatar.PoseAt(t - 1.0 / 30.0, ref effectors, rotations, rotations, positions)) ++ok;
            if (avatar.LatestOutput(y, out ikTip, out ikHead)) ++ok;
        }
        long allocated = GC.GetAllocatedBytesForCurrentThread() - before;
        Expect(ok == 600, ok + " of 600 per-frame calls succeeded");
        Expect(allocated == 0, "180 frames of Step/StepFrame/PoseAt/LatestOutput allocated " + allocated + " bytes");
        Console.WriteLine("DeixisTest: 180 frames of per-frame calls, " + allocated + " managed bytes allocated");
        avatar.Dispose();
    }

    // AvatarGroup (deixis_avatars_step) against the same avatars stepped one
    // by one: the same statuses, fingertips within 0.3 mm (float rounding
    // carried by the autoregressive network), no managed allocation; a
    // disposed avatar in a group throws.
    static void CheckGroup()
    {
        const int n = 3;
        var alone = new Avatar[n];
        var together = new Avatar[n];
        using (Model model = Model.LoadDefault())
            for (int i = 0; i < n; ++i)
            {
                AvatarSettings s = AvatarSettings.Default();
                s.avatarHeightM = 1.5f + 0.15f * i;
                alone[i] = new Avatar(model, s);
                together[i] = new Avatar(model, s);
            }
        var group = new AvatarGroup(together);
        var trackings = new Tracking[n];
        var userTargets = new Vec3[n];
        var avatarTargets = new Vec3[n];
        var statuses = new Status[n];
        var ea = new Effectors();
        var eb = new Effectors();
        double worst = 0.0;
        long before = 0;
        int same = 0;
        for (int frame = 0; frame < 240; ++frame)
        {
            if (frame == 20) before = GC.GetAllocatedBytesForCurrentThread();
            double t = frame / 30.0;
            for (int i = 0; i < n; ++i)
            {
                trackings[i].SetHead(t, new Vec3(0f, 1.6f, 0f), Quat.Identity);
                trackings[i].SetWrist(t, new Vec3(0.22f, 1.3f, 0.35f), Quat.Identity);
                trackings[i].SetFingertip(t, new Vec3(0.22f + 0.05f * (i + 1) * (float)Math.Sin(3.0 * t), 1.3f, 0.5f));
                userTargets[i] = new Vec3(frame < 120 ? 0.5f : 1.3f, 1.2f, 3f);
                avatarTargets[i] = new Vec3(-1f, 1f, 2.5f);
            }
            group.Step(trackings, userTargets, avatarTargets, statuses);
            for (int i = 0; i < n; ++i)
            {
                Tracking k = trackings[i];
                if (alone[i].Step(ref k, userTargets[i], avatarTargets[i]) == statuses[i]) ++same;
                if (!alone[i].PoseAt(t, ref ea) || !together[i].PoseAt(t, ref eb)) continue;
                worst = Math.Max(worst, Math.Abs(ea.fingertipPosition.x - eb.fingertipPosition.x));
                worst = Math.Max(worst, Math.Abs(ea.fingertipPosition.y - eb.fingertipPosition.y));
                worst = Math.Max(worst, Math.Abs(ea.fingertipPosition.z - eb.fingertipPosition.z));
            }
        }
        long allocated = GC.GetAllocatedBytesForCurrentThread() - before;
        Expect(same == 240 * n, same + " of " + 240 * n + " group statuses equal the single steps'");
        Expect(worst < 3e-4, "group fingertips within 0.3 mm of single steps (worst " + worst + " m)");
        Expect(allocated == 0, "220 group steps allocated " + allocated + " managed bytes");
        Console.WriteLine("DeixisTest: AvatarGroup of 3 against single steps, worst fingertip difference " + worst +
                          " m, " + allocated + " managed bytes allocated");
        together[2].Dispose();
        bool threw = false;
        try { group.Step(trackings, userTargets, avatarTargets, statuses); }
        catch (ObjectDisposedException) { threw = true; }
        catch (DeixisException) { threw = true; }
        Expect(threw, "a group with a disposed avatar throws");
        for (int i = 0; i < n; ++i) alone[i].Dispose();
        together[0].Dispose();
        together[1].Dispose();
    }

    static int Main(string[] args)
    {
        if (args.Length != 3)
        {
            Console.Error.WriteLine("usage: mono DeixisTest.exe SESSION.csv CLI.csv LAYOUT.txt");
            return 2;
        }
        try
        {
            Expect(Native.deixis_abi_version() == Native.AbiVersion, "ABI version");
            Console.WriteLine("DeixisTest: libdeixis " + Marshal.PtrToStringAnsi(Native.deixis_version()));
            CheckLayout(args[2]);
            CheckSession(args[0], args[1]);
            CheckErrors(args[0]);
            CheckNoAllocation();
            CheckGroup();
        }
        catch (Exception e)
        {
            Console.Error.WriteLine("DeixisTest: unexpected " + e);
            return 1;
        }
        Console.WriteLine("DeixisTest: " + checks + " checks, " + failures + " failed");
        return failures == 0 ? 0 : 1;
    }
}
